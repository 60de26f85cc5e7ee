// Refinement on synthetic scans made from the generic body: a scaled copy is reached exactly, holes keep
// the photo shape and blend smoothly, arms never land on the torso, feature regions keep their shape (hands
// and feet take a reliable scan), a shared scan index changes nothing, the skin never folds.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "core/raycast/ray_caster.h"
#include "fitting/hanim/hanim.h"
#include "fitting/refine/refine.h"
#include "fitting/refine/stages.h"

namespace station::refine {
namespace {

const body::GenericBody& generic() {
  return body::buildGenericBody();
}

// The generic skin, optionally moved `offset` along its normals.
Mesh genericScan(double offset) {
  Mesh m;
  m.positions = generic().skin.positions;
  m.triangles = generic().skin.triangles;
  const std::vector<Vec3f> n = computeVertexNormals(m);
  for (std::size_t v = 0; v < m.positions.size(); ++v)
    m.positions[v] += offset * n[v].cast<double>();
  m.triangleGroup = generic().triangleSegment;
  return m;
}

// Keeps only the triangles `keep` accepts (vertices are not compacted: fine for the ray caster).
template <class Keep>
Mesh filterTriangles(const Mesh& m, Keep keep) {
  Mesh out = m;
  out.triangles.clear();
  out.triangleGroup.clear();
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    if (!keep(t)) continue;
    out.triangles.push_back(m.triangles[t]);
    out.triangleGroup.push_back(m.triangleGroup[t]);
  }
  return out;
}

// Mean distance of the fitted capture skin to a mesh (closest points), over every vertex or only over the
// surface-superior ones.
double meanDistanceTo(const avatar::FittedBody& fitted, const Mesh& target, bool surfaceOnly = false) {
  auto pos = avatar::capturePositions(generic(), fitted);
  EXPECT_TRUE(pos);
  auto caster = RayCaster::build(target);
  EXPECT_TRUE(caster);
  std::vector<Vec3f> pts;
  for (const Vec3& p : *pos)
    pts.push_back(p.cast<float>());
  std::vector<ClosestPoint> cp(pts.size());
  caster->closestPoints(pts, 1.0f, cp);
  double sum = 0;
  std::size_t count = 0;
  for (std::size_t v = 0; v < cp.size(); ++v) {
    if (surfaceOnly && body::isFeatureSuperior(generic().regions[v])) continue;
    sum += cp[v].distance;
    ++count;
  }
  if (getenv("REFINE_DEBUG")) {
    double worst = 0;
    std::size_t wv = 0;
    for (std::size_t v = 0; v < cp.size(); ++v)
      if (cp[v].distance > worst) {
        worst = cp[v].distance;
        wv = v;
      }
    std::printf("worst %g at v %zu seg %s region %s prov %s\n", worst, wv,
                std::string(hanim::joints()[generic().grid[wv].segment].segment).c_str(),
                body::regionName(generic().regions[wv]), avatar::provenanceName(fitted.provenance[wv]));
  }
  return sum / static_cast<double>(count);
}

// Projection-only options (no alignment, no posture).
RefineOptions projectionOnly() {
  RefineOptions o;
  o.similarityIterations = 0;
  o.rigidIterations = 0;
  o.correctPosture = false;
  o.fitHead = false;
  return o;
}

TEST(Refine, ReachesAScaledCopyOfTheGenericBody) {
  Mesh scan = genericScan(0.0);
  for (Vec3& p : scan.positions)
    p *= 1.03;
  avatar::FittedBody fitted = avatar::genericFitted(generic());
  EXPECT_GT(meanDistanceTo(fitted, scan), 0.005);
  RefineOptions options;
  options.alignMinScale = 0.9;  // the default trusts the photo clone's stature within 1 %
  options.alignMaxScale = 1.1;
  auto report = refineToScan(generic(), scan, {}, options, fitted);
  ASSERT_TRUE(report) << report.error().toString();
  EXPECT_NEAR(report->alignScale, 1.03, 0.005);
  EXPECT_LT(meanDistanceTo(fitted, scan), 0.0005);
  EXPECT_GT(report->scanShare, 0.7);
  // Topology untouched, no triangle flipped against the generic body's orientation.
  auto mesh = avatar::captureMesh(generic(), fitted);
  ASSERT_TRUE(mesh);
  ASSERT_EQ(mesh->triangles.size(), generic().skin.triangles.size());
  std::size_t flipped = 0;
  for (std::size_t t = 0; t < mesh->triangles.size(); ++t) {
    EXPECT_EQ(mesh->triangles[t], generic().skin.triangles[t]);
    if (triangleNormal(*mesh, t).dot(triangleNormal(generic().skin, t)) < 0) ++flipped;
  }
  EXPECT_EQ(flipped, 0u);
  EXPECT_TRUE(avatar::checkFitted(generic(), fitted));
}

TEST(Refine, ProjectionLandsOnAnInflatedScan) {
  const Mesh scan = genericScan(0.005);
  avatar::FittedBody fitted = avatar::genericFitted(generic());
  auto report = refineToScan(generic(), scan, {}, projectionOnly(), fitted);
  ASSERT_TRUE(report) << report.error().toString();
  EXPECT_LT(meanDistanceTo(fitted, scan, true), 0.0005);  // feature regions refuse 5 mm moves
  EXPECT_NEAR(report->initialDistanceMean, 0.005, 0.001);
  EXPECT_LT(report->scanDistanceMean, 0.001);
}

// Rays leave crumpled skin along the normals around it, smooth skin along its own normals.
TEST(Refine, RaysLeaveCrumpledSkinAlongTheSurroundingNormals) {
  // A 21 x 21 grid in the x-z plane (normal +y, 1 cm apart), crumpled: heights -4..+4 mm in a fixed
  // irregular pattern.
  constexpr int kSide = 21;
  constexpr double kStep = 0.01;
  Mesh crumple;
  for (int i = 0; i < kSide; ++i)
    for (int j = 0; j < kSide; ++j)
      crumple.positions.emplace_back(i * kStep, 0.002 * ((i * 7 + j * 13) % 5 - 2), -j * kStep);
  for (int i = 0; i + 1 < kSide; ++i)
    for (int j = 0; j + 1 < kSide; ++j) {
      const auto a = static_cast<std::uint32_t>(i * kSide + j), b = a + kSide;
      crumple.triangles.push_back({a, b, b + 1});
      crumple.triangles.push_back({a, b + 1, a + 1});
    }
  const std::vector<Vec3f> raw = computeVertexNormals(crumple);
  const std::vector<Vec3f> rays = rayNormals(crumple);
  ASSERT_EQ(rays.size(), raw.size());
  const Vec3f up = Vec3f::UnitY();
  std::size_t leaning = 0, straightened = 0;
  for (int i = 4; i < kSide - 4; ++i)
    for (int j = 4; j < kSide - 4; ++j) {
      const std::size_t v = static_cast<std::size_t>(i * kSide + j);
      if (raw[v].dot(up) > std::cos(0.35f)) continue;  // leans by less than 20 degrees
      ++leaning;
      straightened += rays[v].dot(up) > std::cos(0.14f) ? 1 : 0;  // within 8 degrees
    }
  EXPECT_GT(leaning, 25u) << "the crumple's own normals lean every way";
  EXPECT_EQ(straightened, leaning) << "its rays leave it nearly straight up";
  // On the smooth generic skin the rays are the vertex normals, bit for bit, but for a few creases.
  Mesh skin;
  skin.positions = generic().skin.positions;
  skin.triangles = generic().skin.triangles;
  const std::vector<Vec3f> own = computeVertexNormals(skin);
  const std::vector<Vec3f> along = rayNormals(skin);
  std::size_t same = 0;
  for (std::size_t v = 0; v < own.size(); ++v)
    same += own[v] == along[v] ? 1 : 0;
  EXPECT_GT(same, own.size() * 95 / 100) << same << " of " << own.size();
}

TEST(Refine, HoleKeepsPhotoShapeAndBlendsSmoothly) {
  const Mesh full = genericScan(0.006);
  // A 7 cm hole on the front of the chest.
  const Vec3 centre(0.06, 1.30, 0.11);
  const Mesh scan = filterTriangles(full, [&](std::size_t t) {
    const Tri& tri = full.triangles[t];
    const Vec3 c = (full.positions[tri[0]] + full.positions[tri[1]] + full.positions[tri[2]]) / 3.0;
    return (c - centre).norm() > 0.07;
  });
  ASSERT_LT(scan.triangles.size(), full.triangles.size());
  avatar::FittedBody fitted = avatar::genericFitted(generic());
  auto report = refineToScan(generic(), scan, {}, projectionOnly(), fitted);
  ASSERT_TRUE(report) << report.error().toString();
  auto pos = avatar::capturePositions(generic(), fitted);
  ASSERT_TRUE(pos);
  const auto& rest = generic().skin.positions;
  const std::vector<Vec3f> normals = computeVertexNormals(generic().skin);
  std::size_t inHole = 0, notScan = 0;
  double worstStep = 0;
  for (std::size_t v = 0; v < rest.size(); ++v) {
    if ((rest[v] - centre).norm() < 0.04) {
      ++inHole;
      if (fitted.provenance[v] != avatar::Provenance::kScan) ++notScan;
    }
  }
  for (const Tri& t : generic().skin.triangles) {
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = t[k], b = t[(k + 1) % 3];
      if ((rest[a] - centre).norm() > 0.12) continue;  // the hole and its surroundings
      // Offset along the normal: a step between neighbours is a jump of that offset.
      const double oa = ((*pos)[a] - rest[a]).dot(normals[a].cast<double>());
      const double ob = ((*pos)[b] - rest[b]).dot(normals[b].cast<double>());
      const double step = std::abs(oa - ob);
      if (step > worstStep && getenv("REFINE_DEBUG"))
        std::printf("step %g at %u seg %s c %d prov %s / %s\n", step, a,
                    std::string(hanim::joints()[generic().grid[a].segment].segment).c_str(),
                    generic().grid[a].contour, avatar::provenanceName(fitted.provenance[a]),
                    avatar::provenanceName(fitted.provenance[b]));
      worstStep = std::max(worstStep, step);
    }
  }
  ASSERT_GT(inHole, 5u);
  EXPECT_EQ(notScan, inHole);   // nothing in the hole claims to come from the scan
  EXPECT_LT(worstStep, 0.001);  // the offset from the photo shape changes by < 1 mm between neighbours
  EXPECT_GT(report->blendedShare, 0.0);
}

TEST(Refine, ArmVerticesNeverLandOnTheTorso) {
  // The inner faces of the arms are missing, so their normals reach the torso; the segment gate refuses.
  const Mesh full = genericScan(0.0);
  const int lUpper = *hanim::segmentIndex("l_upperarm"), lFore = *hanim::segmentIndex("l_forearm");
  const int rUpper = *hanim::segmentIndex("r_upperarm"), rFore = *hanim::segmentIndex("r_forearm");
  auto isArm = [&](int s) { return s == lUpper || s == lFore || s == rUpper || s == rFore; };
  std::vector<int> torso;
  for (const char* name : {"pelvis", "l5", "l3", "l1", "t10", "t6", "t1", "c4", "c2", "skull"})
    torso.push_back(*hanim::segmentIndex(name));
  auto isTorso = [&](int s) { return std::find(torso.begin(), torso.end(), s) != torso.end(); };
  const Mesh scan = filterTriangles(full, [&](std::size_t t) {
    if (!isArm(full.triangleGroup[t])) return true;
    const Vec3 n = triangleNormal(full, t);
    const Tri& tri = full.triangles[t];
    const double x = full.positions[tri[0]].x();
    return !(x > 0 ? n.x() < -0.3 : n.x() > 0.3);  // drop faces looking at the torso
  });
  RefineOptions options = projectionOnly();
  options.maxDistance = 0.08;  // far enough to reach the torso from the inner arm
  avatar::FittedBody fitted = avatar::genericFitted(generic());
  auto report = refineToScan(generic(), scan, {}, options, fitted);
  ASSERT_TRUE(report) << report.error().toString();
  auto pos = avatar::capturePositions(generic(), fitted);
  ASSERT_TRUE(pos);
  auto caster = RayCaster::build(scan);
  ASSERT_TRUE(caster);
  std::size_t armOnScan = 0, onTorso = 0;
  for (std::size_t v = 0; v < pos->size(); ++v) {
    const body::VertexGrid& g = generic().grid[v];
    if (!isArm(g.segment) || g.contour < 2 || fitted.provenance[v] != avatar::Provenance::kScan) continue;
    ++armOnScan;
    const ClosestPoint c = caster->closestPoint((*pos)[v].cast<float>(), 0.05f);
    if (c.found() && isTorso(scan.triangleGroup[c.triangle])) {
      ++onTorso;
      if (getenv("REFINE_DEBUG"))
        std::printf("arm %zu seg %d c %d on %d\n", v, g.segment, g.contour, scan.triangleGroup[c.triangle]);
    }
  }
  EXPECT_GT(armOnScan, 100u);
  EXPECT_EQ(onTorso, 0u);
  EXPECT_GT(report->refusedSegment + report->refusedNormal, 0u);
}

TEST(Refine, FeatureRegionsKeepPhotoShape) {
  // Scan 3 mm outside the body, with the inner feature vertices (two rings inside their region) pushed 8 mm
  // further, and confidence 0.6 everywhere (below the feature threshold).
  Mesh scan = genericScan(0.003);
  const std::vector<Vec3f> n = computeVertexNormals(generic().skin);
  const auto nb = vertexNeighbours(scan.positions.size(), generic().skin.triangles);
  std::vector<std::uint8_t> inner(scan.positions.size(), 0);
  for (std::size_t v = 0; v < scan.positions.size(); ++v) {
    if (!body::isFeatureSuperior(generic().regions[v])) continue;
    bool ok = true;
    for (std::uint32_t u : nb[v]) {
      if (!body::isFeatureSuperior(generic().regions[u])) ok = false;
      for (std::uint32_t w : nb[u])
        if (!body::isFeatureSuperior(generic().regions[w])) ok = false;
    }
    inner[v] = ok ? 1 : 0;
  }
  for (std::size_t v = 0; v < scan.positions.size(); ++v)
    if (inner[v]) scan.positions[v] += 0.008 * n[v].cast<double>();
  const std::vector<float> confidence(scan.positions.size(), 0.6f);
  avatar::FittedBody fitted = avatar::genericFitted(generic());
  auto report = refineToScan(generic(), scan, confidence, projectionOnly(), fitted);
  ASSERT_TRUE(report) << report.error().toString();
  auto pos = avatar::capturePositions(generic(), fitted);
  ASSERT_TRUE(pos);
  // Shape kept: the displacement of an inner feature vertex is the mean of its neighbours' (a smooth field
  // carried in from the surrounding skin), never the 8 mm bump.
  std::size_t features = 0, kept = 0;
  double worstRough = 0, meanAlong = 0;
  for (std::size_t v = 0; v < pos->size(); ++v) {
    if (!inner[v]) continue;
    ++features;
    if (fitted.provenance[v] == avatar::Provenance::kFeature) ++kept;
    const Vec3 d = (*pos)[v] - generic().skin.positions[v];
    Vec3 around = Vec3::Zero();
    for (std::uint32_t u : nb[v])
      around += (*pos)[u] - generic().skin.positions[u];
    around /= static_cast<double>(nb[v].size());
    worstRough = std::max(worstRough, (d - around).norm());
    meanAlong += d.dot(n[v].cast<double>());
  }
  ASSERT_GT(features, 100u);
  meanAlong /= static_cast<double>(features);
  EXPECT_EQ(kept, features);
  EXPECT_LT(worstRough, 0.0005);
  EXPECT_LT(meanAlong, 0.005);  // about the 3 mm of the surrounding skin, not 11 mm
  EXPECT_GT(report->scanShare, 0.5);
}

TEST(Refine, HandsAndFeetTakeAReliableScan) {
  // Scan 3 mm outside, every feature region a further 5 mm out, full confidence: hand and foot vertices land
  // on the scan (within 1.5 mm), face features (8 mm > their 4 mm gate) keep the photo shape.
  Mesh scan = genericScan(0.003);
  const std::vector<Vec3f> n = computeVertexNormals(generic().skin);
  auto extremity = [](body::Region r) { return r == body::Region::kHand || r == body::Region::kFoot; };
  for (std::size_t v = 0; v < scan.positions.size(); ++v)
    if (body::isFeatureSuperior(generic().regions[v])) scan.positions[v] += 0.005 * n[v].cast<double>();
  avatar::FittedBody fitted = avatar::genericFitted(generic());
  auto report = refineToScan(generic(), scan, {}, projectionOnly(), fitted);
  ASSERT_TRUE(report) << report.error().toString();
  auto pos = avatar::capturePositions(generic(), fitted);
  ASSERT_TRUE(pos);
  std::size_t hands = 0, handsOnScan = 0, face = 0, faceKept = 0;
  double handAlong = 0;
  for (std::size_t v = 0; v < pos->size(); ++v) {
    const body::Region r = generic().regions[v];
    const double along = ((*pos)[v] - generic().skin.positions[v]).dot(n[v].cast<double>());
    if (extremity(r)) {
      ++hands;
      handAlong += along;
      if (fitted.provenance[v] == avatar::Provenance::kScan && std::abs(along - 0.008) < 0.0015)
        ++handsOnScan;
    } else if (body::isFeatureSuperior(r)) {
      ++face;
      if (fitted.provenance[v] == avatar::Provenance::kFeature) ++faceKept;
    }
  }
  ASSERT_GT(hands, 500u);
  EXPECT_GT(static_cast<double>(handsOnScan) / hands, 0.8);
  EXPECT_GT(handAlong / hands, 0.006);
  ASSERT_GT(face, 50u);
  EXPECT_GT(static_cast<double>(faceKept) / face, 0.8);
}

TEST(Refine, SharedScanIndexGivesTheSameResult) {
  Mesh scan = genericScan(0.004);
  for (Vec3& p : scan.positions)
    p *= 1.01;
  avatar::FittedBody a = avatar::genericFitted(generic()), b = a;
  auto ra = refineToScan(generic(), scan, {}, RefineOptions{}, a);
  ASSERT_TRUE(ra) << ra.error().toString();
  auto index = buildScanIndex(scan, {});
  ASSERT_TRUE(index);
  auto rb = refineToScan(generic(), *index, RefineOptions{}, b);
  ASSERT_TRUE(rb) << rb.error().toString();
  double worst = 0;
  for (std::size_t v = 0; v < a.restPositions.size(); ++v)
    worst = std::max(worst, (a.restPositions[v] - b.restPositions[v]).norm());
  EXPECT_LT(worst, 1e-9);
  EXPECT_GT(ra->indexMs, 0.0);
  EXPECT_EQ(rb->indexMs, 0.0);
  // An index that does not match its mesh is refused, not dereferenced.
  const Mesh other;
  index->mesh = &other;
  EXPECT_FALSE(refineToScan(generic(), *index, RefineOptions{}, b));
}

TEST(Refine, NoFlippedTriangleAgainstTheGenericBody) {
  // A rough scan (1.5 mm noise along the normal, a 2 cm dent over the chest) must not fold the skin: no
  // triangle of the refined rest shape faces against the generic body's.
  Mesh scan = genericScan(0.002);
  const std::vector<Vec3f> n = computeVertexNormals(generic().skin);
  std::uint64_t state = 12345;
  auto noise = [&] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return (static_cast<double>(state >> 11) / 9007199254740992.0 - 0.5) * 2.0;
  };
  for (std::size_t v = 0; v < scan.positions.size(); ++v) {
    scan.positions[v] += 0.0015 * noise() * n[v].cast<double>();
    const Vec3& p = generic().skin.positions[v];
    const double r = std::hypot(p.x(), p.y() - 1.3);
    if (p.z() > 0 && r < 0.06) scan.positions[v] -= 0.02 * (1 - r / 0.06) * n[v].cast<double>();
  }
  avatar::FittedBody fitted = avatar::genericFitted(generic());
  auto report = refineToScan(generic(), scan, {}, projectionOnly(), fitted);
  ASSERT_TRUE(report) << report.error().toString();
  Mesh rest;
  rest.positions = fitted.restPositions;
  rest.triangles = generic().skin.triangles;
  std::size_t flipped = 0;
  for (std::size_t t = 0; t < rest.triangles.size(); ++t)
    if (triangleNormal(rest, t).dot(triangleNormal(generic().skin, t)) < 0) ++flipped;
  EXPECT_EQ(flipped, 0u);
  EXPECT_GT(report->scanShare, 0.5);
}

TEST(Refine, PostureCorrectionBringsTheHeadBack) {
  // The head and neck tipped 6 degrees forward about the neck base (vc4): posture correction fits the
  // neck as one rigid part, a few degrees per pass, and takes most of the tilt out.
  auto scan = buildScanIndex(genericScan(0.0), {});
  ASSERT_TRUE(scan) << scan.error().toString();
  avatar::FittedBody fitted = avatar::genericFitted(generic());
  const int vc4 = *hanim::jointIndex("vc4");
  const double tilt = 6.0 * 3.14159265358979323846 / 180.0;
  ASSERT_TRUE(rotateJointWorld(fitted, vc4, Eigen::AngleAxisd(tilt, Vec3::UnitX()).toRotationMatrix()));
  const Eigen::Quaterniond tilted = fitted.pose.rotations[vc4];
  const double before = tilted.angularDistance(Eigen::Quaterniond::Identity());
  ASSERT_NEAR(before, tilt, 1e-6);
  auto result = correctPosture(generic(), *scan, RefineOptions{}, fitted);
  ASSERT_TRUE(result) << result.error().toString();
  // The head's orientation in the world (the nod is taken back at vc4 and vc2 together).
  auto world = avatar::captureJointWorld(fitted);
  ASSERT_TRUE(world);
  const Eigen::Quaterniond head((*world)[*hanim::jointIndex("skullbase")].linear());
  const double after = head.angularDistance(Eigen::Quaterniond::Identity());
  EXPECT_LT(after, 0.35 * tilt) << "the head still " << after * 180 / 3.14159265358979323846
                                << " degrees off";
  bool reported = false;
  for (const PostureResult::Change& c : result->changes)
    if (c.joint == "vc4") reported = c.correspondences >= 30;
  EXPECT_TRUE(reported);
}

TEST(Refine, TheNeckNodIsSharedByTheUpperNeck) {
  // The scan's head leans forward the way a neck bends, over its vertebrae: 4 degrees at the neck base
  // (vc4) and 6 at the upper neck (vc2). Posture correction turns both and the neck's skin lands on the
  // scan; turned at vc4 alone (the old fit) the upper neck stayed straight and its skin 1-2 mm off.
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  avatar::FittedBody leaning = avatar::genericFitted(generic());
  const int vc4 = *hanim::jointIndex("vc4"), vc2 = *hanim::jointIndex("vc2");
  ASSERT_TRUE(rotateJointWorld(leaning, vc4, Eigen::AngleAxisd(4 * kDeg, Vec3::UnitX()).toRotationMatrix()));
  ASSERT_TRUE(rotateJointWorld(leaning, vc2, Eigen::AngleAxisd(6 * kDeg, Vec3::UnitX()).toRotationMatrix()));
  Mesh scanMesh = genericScan(0.0);
  auto posed = avatar::capturePositions(generic(), leaning);
  ASSERT_TRUE(posed);
  scanMesh.positions = *posed;
  auto scan = buildScanIndex(scanMesh, {});
  ASSERT_TRUE(scan) << scan.error().toString();
  avatar::FittedBody fitted = avatar::genericFitted(generic());
  auto result = correctPosture(generic(), *scan, RefineOptions{}, fitted);
  ASSERT_TRUE(result) << result.error().toString();
  const double upper = fitted.pose.rotations[vc2].angularDistance(Eigen::Quaterniond::Identity()) / kDeg;
  EXPECT_GT(upper, 3.0) << "the upper neck turned " << upper << " degrees of the scan's 6";
  double vc2Reported = -1;
  for (const PostureResult::Change& c : result->changes)
    if (c.joint == "vc2") vc2Reported = c.angleDeg;
  EXPECT_NEAR(vc2Reported, upper, 1e-6) << "the report lists the upper neck's turn";
  // The neck's skin (the c4 and c2 segments) against the leaning body's.
  auto pos = avatar::capturePositions(generic(), fitted);
  ASSERT_TRUE(pos);
  double sum = 0;
  std::size_t count = 0;
  for (std::size_t v = 0; v < pos->size(); ++v) {
    const int segment = generic().grid[v].segment;
    if (segment != vc4 && segment != vc2) continue;
    sum += ((*pos)[v] - (*posed)[v]).norm();
    ++count;
  }
  ASSERT_GT(count, 50u);
  EXPECT_LT(sum / static_cast<double>(count), 0.0008) << "neck skin mean " << sum / count * 1000 << " mm off";
}

TEST(Refine, PostureCurlsTheFingersAndToesOntoTheScan) {
  // The scan: the generic body with every finger curled 30 degrees in each of its two outer joints, the
  // thumb bent 25 degrees in its last two and the toes 20 degrees down. Posture correction, starting from
  // the straight generic hand and foot, fits each phalanx and the toes: the last phalanges (fingertips)
  // come within a few millimetres of the scan's.
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  const avatar::FittedBody straight = avatar::genericFitted(generic());
  avatar::FittedBody curled = straight;
  std::vector<int> tips;  // the joints of the last phalanges (and the toes) whose skin is measured
  auto jointId = [](const std::string& name) { return *hanim::jointIndex(name); };
  // Mean capture position of the skin joint `j` dominates (weight >= 0.7).
  auto skinOf = [&](const avatar::FittedBody& f, int j) {
    auto pos = avatar::capturePositions(generic(), f);
    EXPECT_TRUE(pos);
    Vec3 sum = Vec3::Zero();
    int count = 0;
    for (std::size_t v = 0; v < generic().weights.size(); ++v)
      if (generic().weights[v].joints[0] == j && generic().weights[v].weights[0] >= 0.7f) {
        sum += (*pos)[v];
        ++count;
      }
    return Vec3(sum / std::max(count, 1));
  };
  for (const std::string side : {"l_", "r_"}) {
    auto centres = avatar::captureJointCentres(curled);
    ASSERT_TRUE(centres) << centres.error().toString();
    // Flexion about the knuckle line (index to pinky base); the thumb about the axis across its own
    // phalanx and the knuckle line.
    const Vec3 knuckles =
        ((*centres)[jointId(side + "pinky1")] - (*centres)[jointId(side + "index1")]).normalized();
    for (const std::string finger : {"index", "middle", "ring", "pinky", "thumb"}) {
      const bool thumb = finger == "thumb";
      const int last = jointId(side + finger + "3");
      for (int phalanx = 2; phalanx <= 3; ++phalanx) {
        const int j = jointId(side + finger + std::to_string(phalanx));
        auto now = avatar::captureJointCentres(curled);
        ASSERT_TRUE(now);
        Vec3 axis = knuckles;
        if (thumb) axis = ((*now)[last] - (*now)[jointId(side + "thumb1")]).cross(knuckles).normalized();
        const double angle = (thumb ? 25.0 : 30.0) * kDeg;
        // Sign: the fingertip moves towards the midline (flexion of a hand hanging at the side).
        avatar::FittedBody trial = curled;
        ASSERT_TRUE(rotateJointWorld(trial, j, Eigen::AngleAxisd(angle, axis).toRotationMatrix()));
        const double sign = std::abs(skinOf(trial, last).x()) <= std::abs(skinOf(curled, last).x()) ? 1 : -1;
        ASSERT_TRUE(rotateJointWorld(curled, j, Eigen::AngleAxisd(sign * angle, axis).toRotationMatrix()));
      }
      tips.push_back(last);
    }
    // Toes 20 degrees down about the foot's transverse axis.
    ASSERT_TRUE(rotateJointWorld(curled, jointId(side + "midtarsal"),
                                 Eigen::AngleAxisd(20.0 * kDeg, Vec3::UnitX()).toRotationMatrix()));
    tips.push_back(jointId(side + "metatarsal"));
  }
  auto scanMesh = avatar::captureMesh(generic(), curled);
  ASSERT_TRUE(scanMesh) << scanMesh.error().toString();
  auto scan = buildScanIndex(*scanMesh, {});
  ASSERT_TRUE(scan) << scan.error().toString();
  // The skin the tip joints dominate, straight and curled (same vertices: the distance is per vertex).
  std::vector<std::uint32_t> tipSkin;
  for (std::size_t v = 0; v < generic().weights.size(); ++v) {
    const body::SkinWeights& w = generic().weights[v];
    if (w.weights[0] >= 0.7f && std::find(tips.begin(), tips.end(), w.joints[0]) != tips.end())
      tipSkin.push_back(static_cast<std::uint32_t>(v));
  }
  ASSERT_GT(tipSkin.size(), 200u);
  auto truth = avatar::capturePositions(generic(), curled);
  ASSERT_TRUE(truth);
  auto tipError = [&](const avatar::FittedBody& f, double& worst) {
    auto pos = avatar::capturePositions(generic(), f);
    EXPECT_TRUE(pos);
    double sum = 0;
    worst = 0;
    for (std::uint32_t v : tipSkin) {
      const double d = ((*pos)[v] - (*truth)[v]).norm();
      sum += d;
      worst = std::max(worst, d);
    }
    return sum / static_cast<double>(tipSkin.size());
  };
  avatar::FittedBody fitted = straight;
  double worstBefore = 0, worstAfter = 0;
  const double before = tipError(fitted, worstBefore);
  ASSERT_GT(before, 0.01) << "the curl moved the fingertips only " << before << " m";
  auto result = correctPosture(generic(), *scan, RefineOptions{}, fitted);
  ASSERT_TRUE(result) << result.error().toString();
  const double after = tipError(fitted, worstAfter);
  if (getenv("REFINE_DEBUG"))
    std::printf("tips: mean %.2f -> %.2f mm, worst %.2f -> %.2f mm\n", 1000 * before, 1000 * after,
                1000 * worstBefore, 1000 * worstAfter);
  EXPECT_LT(after, 0.003) << "fingertips and toes " << 1000 * after << " mm off on average (" << 1000 * before
                          << " mm before), worst " << 1000 * worstAfter << " mm";
  EXPECT_LT(worstAfter, 0.4 * worstBefore);
  bool reported = false;
  for (const PostureResult::Change& c : result->changes)
    if (c.joint == "l_index3") reported = c.angleDeg > 10 && c.correspondences >= 12;
  EXPECT_TRUE(reported) << "l_index3 not fitted";
}

// The generic body with its left hand `left` times and its right hand `right` times as long (rest shape
// stretched along the wrist -> hand axis ahead of the wrist, joints with it).
avatar::FittedBody handsStretched(double left, double right) {
  avatar::FittedBody f = avatar::genericFitted(generic());
  for (const auto& [side, factor] : {std::pair<std::string, double>{"l_", left}, {"r_", right}}) {
    const int wrist = *hanim::jointIndex(side + "wrist");
    std::vector<double> w(f.restPositions.size(), 0.0);
    Vec3 sum = Vec3::Zero();
    double total = 0;
    for (std::size_t v = 0; v < w.size(); ++v) {
      for (int k = 0; k < body::kMaxInfluences; ++k) {
        const int joint = generic().weights[v].joints[k];
        if (joint >= 0 && hanim::isAncestorOrSelf(wrist, joint)) w[v] += generic().weights[v].weights[k];
      }
      if (w[v] >= 0.5) {
        sum += f.restPositions[v];
        total += 1;
      }
    }
    const Vec3 c = f.restJointCentres[wrist];
    const Vec3 axis = (sum / total - c).normalized();
    for (std::size_t v = 0; v < w.size(); ++v) {
      const double t = (f.restPositions[v] - c).dot(axis);
      if (t > 0) f.restPositions[v] += w[v] * (factor - 1) * t * axis;
    }
    for (int j = 0; j < hanim::kJointCount; ++j) {
      const double t = (f.restJointCentres[j] - c).dot(axis);
      if (j != wrist && hanim::isAncestorOrSelf(wrist, j) && t > 0)
        f.restJointCentres[j] += (factor - 1) * t * axis;
    }
  }
  return f;
}

TEST(Refine, HandLengthsReachTheScansFingertips) {
  // The scan: the generic body with a left hand 12 % longer and a right hand 10 % shorter. The length fit,
  // from the generic hands, finds both stretches and the fingertips land within a few millimetres.
  const avatar::FittedBody truthBody = handsStretched(1.12, 0.90);
  auto scanMesh = avatar::captureMesh(generic(), truthBody);
  ASSERT_TRUE(scanMesh) << scanMesh.error().toString();
  auto scan = buildScanIndex(*scanMesh, {});
  ASSERT_TRUE(scan) << scan.error().toString();
  avatar::FittedBody fitted = avatar::genericFitted(generic());
  auto result = fitHandLengths(generic(), *scan, RefineOptions{}, fitted);
  ASSERT_TRUE(result) << result.error().toString();
  ASSERT_EQ(result->parts.size(), 2u);
  EXPECT_EQ(result->parts[0].joint, "l_wrist");
  EXPECT_NEAR(result->parts[0].scale, 1.12, 0.02);
  EXPECT_NEAR(result->parts[1].scale, 0.90, 0.02);
  EXPECT_GT(result->parts[0].scanPoints, 150u);
  // Hand skin against the truth, per vertex (same topology).
  auto fittedPos = avatar::capturePositions(generic(), fitted);
  auto truthPos = avatar::capturePositions(generic(), truthBody);
  ASSERT_TRUE(fittedPos && truthPos);
  double worst = 0;
  for (std::size_t v = 0; v < fittedPos->size(); ++v)
    if (generic().regions[v] == body::Region::kHand)
      worst = std::max(worst, ((*fittedPos)[v] - (*truthPos)[v]).norm());
  EXPECT_LT(worst, 0.004) << "hand skin up to " << 1000 * worst << " mm off the stretched hands";
  // Without the fingers in the scan (a hole from the knuckles on) the lengths stay.
  Mesh noHands = filterTriangles(*scanMesh, [&](std::size_t t) {
    for (int k = 0; k < 3; ++k) {
      const body::SkinWeights& w = generic().weights[generic().skin.triangles[t][k]];
      for (int i = 0; i < body::kMaxInfluences; ++i) {
        const int joint = w.joints[i];
        if (joint < 0 || w.weights[i] <= 0.3f) continue;
        if (std::string(hanim::joints()[joint].name).find("_wrist") != std::string::npos) continue;
        for (const char* wrist : {"l_wrist", "r_wrist"})
          if (hanim::isAncestorOrSelf(*hanim::jointIndex(wrist), joint)) return false;
      }
    }
    return true;
  });
  auto holed = buildScanIndex(noHands, {});
  ASSERT_TRUE(holed);
  avatar::FittedBody untouched = avatar::genericFitted(generic());
  auto none = fitHandLengths(generic(), *holed, RefineOptions{}, untouched);
  ASSERT_TRUE(none);
  for (const LengthFitResult::Part& p : none->parts)
    EXPECT_NEAR(p.scale, 1.0, 0.03) << p.joint << " with " << p.scanPoints << " scan points";
}

TEST(Refine, UnscannedCrownKeepsThePhotoClonesPlace) {
  // The scan lacks the top of the head (hair the range heads lose). Projection is given the photo clone's
  // capture skin as it was before alignment and posture, here 6 mm higher than the body it refines: the
  // crown, which nothing scanned, goes there; the face and the rest stay on the scan.
  const Mesh full = genericScan(0.0);
  double top = -1e9;
  for (const Vec3& p : full.positions)
    top = std::max(top, p.y());
  const Mesh scan = filterTriangles(
      full, [&](std::size_t t) { return full.positions[full.triangles[t][0]].y() < top - 0.06; });
  auto index = buildScanIndex(scan, {});
  ASSERT_TRUE(index) << index.error().toString();
  avatar::FittedBody fitted = avatar::genericFitted(generic());
  std::vector<Vec3> anchor = generic().skin.positions;
  for (Vec3& p : anchor)
    p.y() += 0.006;
  auto without = fitted;
  ASSERT_TRUE(projectToScan(generic(), *index, projectionOnly(), without));
  auto result = projectToScan(generic(), *index, projectionOnly(), fitted, anchor);
  ASSERT_TRUE(result) << result.error().toString();
  auto pos = avatar::capturePositions(generic(), fitted);
  auto plain = avatar::capturePositions(generic(), without);
  ASSERT_TRUE(pos && plain);
  double crownRise = 0, plainRise = 0, bodyMove = 0;
  int crown = 0, body = 0;
  for (std::size_t v = 0; v < pos->size(); ++v) {
    const double y = generic().skin.positions[v].y();
    if (y > top - 0.02) {
      crownRise += (*pos)[v].y() - y;
      plainRise += (*plain)[v].y() - y;
      ++crown;
    } else if (y < top - 0.3) {
      bodyMove += ((*pos)[v] - generic().skin.positions[v]).norm();
      ++body;
    }
  }
  ASSERT_GT(crown, 10);
  EXPECT_NEAR(crownRise / crown, 0.006, 0.001) << "the unscanned crown keeps the anchor's height";
  EXPECT_NEAR(plainRise / crown, 0.0, 0.001) << "without an anchor it keeps the refined body's";
  EXPECT_LT(bodyMove / body, 0.0005) << "the scanned body stays on the scan";
}

TEST(Refine, HeadFitMovesAndScalesTheHead) {
  // The stand-in's head 10 % too small, 2 cm forward and 1 cm low (rest shape, skull joint with it): the
  // head fit brings it back onto the scan (the generic body) before projection.
  auto scan = buildScanIndex(genericScan(0.0), {});
  ASSERT_TRUE(scan) << scan.error().toString();
  avatar::FittedBody fitted = avatar::genericFitted(generic());
  const int skull = *hanim::jointIndex("skullbase");
  std::vector<std::uint32_t> head;
  Vec3 c = Vec3::Zero();
  for (std::size_t v = 0; v < generic().weights.size(); ++v) {
    const body::SkinWeights& w = generic().weights[v];
    if (w.joints[0] == skull && w.weights[0] >= 0.999f) {
      head.push_back(static_cast<std::uint32_t>(v));
      c += fitted.restPositions[v];
    }
  }
  ASSERT_GT(head.size(), 300u);
  c /= static_cast<double>(head.size());
  const Vec3 shift(0.0, -0.01, 0.02);
  auto move = [&](const Vec3& p) -> Vec3 { return c + 0.9 * (p - c) + shift; };
  for (std::size_t v = 0; v < generic().weights.size(); ++v) {
    double w = 0;
    for (int k = 0; k < body::kMaxInfluences; ++k)
      if (generic().weights[v].joints[k] == skull) w += generic().weights[v].weights[k];
    fitted.restPositions[v] += w * (move(fitted.restPositions[v]) - fitted.restPositions[v]);
  }
  fitted.restJointCentres[skull] = move(fitted.restJointCentres[skull]);
  auto headDistance = [&] {
    auto pos = avatar::capturePositions(generic(), fitted);
    EXPECT_TRUE(pos);
    double worst = 0;
    for (std::uint32_t v : head)
      worst = std::max(worst, ((*pos)[v] - generic().skin.positions[v]).norm());
    return worst;
  };
  ASSERT_GT(headDistance(), 0.025);
  auto result = fitHead(generic(), *scan, RefineOptions{}, fitted);
  ASSERT_TRUE(result) << result.error().toString();
  EXPECT_LT(headDistance(), 0.003) << "after " << result->iterations << " iterations";
  for (int e = 0; e < 3; ++e)
    EXPECT_NEAR(result->scale[e], 1.0 / 0.9, 0.02) << "axis " << e << ": " << result->scale.transpose();
  // The head centre went back (about the 2 cm forward; the height trades against the scale of the open
  // head bottom).
  EXPECT_NEAR(result->translation.z(), -shift.z(), 0.004) << result->translation.transpose();
  EXPECT_LT(result->rotationDeg, 3.0);  // sum of the per-iteration turns (none was applied)
  EXPECT_GT(result->correspondences, 300u);
  EXPECT_LT(result->meanDistanceAfter, 0.2 * result->meanDistanceBefore);
  // The rest of the body did not move.
  EXPECT_LT(meanDistanceTo(fitted, generic().skin, true), 0.002);
}

TEST(Refine, ExtremityOptionsAreChecked) {
  RefineOptions o;
  o.extremityMinConfidence = 1.5;
  EXPECT_FALSE(checkRefineOptions(o));
  o = RefineOptions{};
  o.extremityMaxNormalAngleDeg = 200;
  EXPECT_FALSE(checkRefineOptions(o));
  o = RefineOptions{};
  o.extremityMaxDistance = -0.01;
  EXPECT_FALSE(checkRefineOptions(o));
  o = RefineOptions{};
  o.extremityPosturePasses = -1;
  EXPECT_FALSE(checkRefineOptions(o));
  o = RefineOptions{};
  o.extremityPostureMaxNormalAngleDeg = 95;
  EXPECT_FALSE(checkRefineOptions(o));
  // The posture keys read from the config, and the per-joint posture changes in the report JSON.
  const ConfigSchema schema = refineConfigSchema();  // the config refers to it
  auto config = Config::parse(
      "fitting:\n  refine:\n    extremity_posture_passes: 2\n    extremity_posture_max_normal_angle_deg: "
      "50\n",
      "test", schema);
  ASSERT_TRUE(config) << config.error().toString();
  auto read = refineOptionsFromConfig(*config);
  ASSERT_TRUE(read) << read.error().toString();
  EXPECT_EQ(read->extremityPosturePasses, 2);
  EXPECT_DOUBLE_EQ(read->extremityPostureMaxNormalAngleDeg, 50.0);
  RefineReport report;
  report.posture.push_back({"l_index3", 12.5, 20});
  EXPECT_NE(refineReportJson(report).find("\"l_index3\""), std::string::npos);
  EXPECT_TRUE(checkRefineOptions(RefineOptions{}));
}

TEST(Refine, RefusesBadInput) {
  avatar::FittedBody fitted = avatar::genericFitted(generic());
  const Mesh empty;
  EXPECT_FALSE(refineToScan(generic(), empty, {}, RefineOptions{}, fitted));
  const Mesh scan = genericScan(0.0);
  const std::vector<float> wrongSize(3, 1.0f);
  auto r = refineToScan(generic(), scan, wrongSize, RefineOptions{}, fitted);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message().find("confidence"), std::string::npos);
  RefineOptions bad;
  bad.maxDistance = -1;
  EXPECT_FALSE(refineToScan(generic(), scan, {}, bad, fitted));
}

TEST(Refine, ConfigRoundTrip) {
  const ConfigSchema schema = refineConfigSchema();
  // The options a refine config section gives (parse, then read).
  auto optionsFrom = [&](const std::string& yaml) -> Result<RefineOptions> {
    STATION_ASSIGN_OR_RETURN(const Config config, Config::parse(yaml, "test", schema));
    return refineOptionsFromConfig(config);
  };
  auto options = optionsFrom("fitting:\n  refine:\n    max_distance: 0.03\n    enabled: false\n");
  ASSERT_TRUE(options) << options.error().toString();
  EXPECT_DOUBLE_EQ(options->maxDistance, 0.03);
  EXPECT_FALSE(options->enabled);
  EXPECT_EQ(options->projectionRounds, RefineOptions{}.projectionRounds);
  EXPECT_FALSE(Config::parse("fitting:\n  refine:\n    max_distance: -2\n", "test", schema));
  // The head fit and re-landing keys.
  auto ho = optionsFrom(
      "fitting:\n  refine:\n    fit_head: true\n    head_iterations: 5\n    head_min_scale: 0.9\n"
      "    head_max_scale: 1.1\n    head_stay_weight: 0.5\n    reland_passes: 0\n    reland_distance: "
      "0.01\n");
  ASSERT_TRUE(ho) << ho.error().toString();
  EXPECT_TRUE(ho->fitHead);
  EXPECT_EQ(ho->headIterations, 5);
  EXPECT_DOUBLE_EQ(ho->headMinScale, 0.9);
  EXPECT_DOUBLE_EQ(ho->headMaxScale, 1.1);
  EXPECT_DOUBLE_EQ(ho->headStayWeight, 0.5);
  EXPECT_EQ(ho->relandPasses, 0);
  EXPECT_DOUBLE_EQ(ho->relandDistance, 0.01);
  // The hand length and crown keys (session 7).
  auto lo = optionsFrom(
      "fitting:\n  refine:\n    fit_hand_lengths: false\n    hand_length_max_change: 0.2\n"
      "    keep_unscanned_crown: false\n");
  ASSERT_TRUE(lo) << lo.error().toString();
  EXPECT_FALSE(lo->fitHandLengths);
  EXPECT_DOUBLE_EQ(lo->handLengthMaxChange, 0.2);
  EXPECT_FALSE(lo->keepUnscannedCrown);
  EXPECT_TRUE(RefineOptions{}.fitHandLengths && RefineOptions{}.keepUnscannedCrown);
  EXPECT_FALSE(Config::parse("fitting:\n  refine:\n    hand_length_max_change: 0.8\n", "test", schema))
      << "a stretch bound beyond the key's range is refused";
  RefineOptions bad;
  bad.headMinScale = 1.2;
  EXPECT_FALSE(checkRefineOptions(bad));
  bad = RefineOptions{};
  bad.relandDistance = 0;
  EXPECT_FALSE(checkRefineOptions(bad));
}

}  // namespace
}  // namespace station::refine
