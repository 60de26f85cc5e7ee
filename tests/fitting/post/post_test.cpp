// Post-processing: joint correction keeps the skin in place, crossing contours are reordered, seams stay
// stuck, the shoulder spline repairs a dent, and topology never changes.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "fitting/hanim/hanim.h"
#include "fitting/measure/measure.h"
#include "fitting/post/post.h"

namespace station::post {
namespace {

const body::GenericBody& generic() {
  return body::buildGenericBody();
}

int joint(const char* name) {
  return *hanim::jointIndex(name);
}

TEST(Post, JointMovesToContourCentreAndSkinStays) {
  avatar::FittedBody fitted = avatar::genericFitted(generic());
  fitted.pose.rotations[joint("l_elbow")] = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Vec3::UnitX()));
  fitted.pose.rotations[joint("r_knee")] = Eigen::Quaterniond(Eigen::AngleAxisd(-0.5, Vec3::UnitX()));
  fitted.pose.rotations[joint("l_shoulder")] = Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Vec3::UnitZ()));
  for (const char* name : {"l_elbow", "r_knee"}) {
    auto before = avatar::capturePositions(generic(), fitted);
    ASSERT_TRUE(before);
    // Push the centre 1.5 cm off, then correct it back onto the contour centre.
    auto centres = avatar::captureJointCentres(fitted);
    ASSERT_TRUE(centres);
    auto off =
        moveJointCentre(generic(), fitted, joint(name), (*centres)[joint(name)] + Vec3(0.015, 0, 0.01));
    ASSERT_TRUE(off) << off.error().toString();
    EXPECT_LT(*off, 1e-6);
    auto target = jointContourCentre(generic(), fitted, joint(name));
    ASSERT_TRUE(target);
    auto drift = moveJointCentre(generic(), fitted, joint(name), *target);
    ASSERT_TRUE(drift) << drift.error().toString();
    EXPECT_LT(*drift, 1e-6);
    auto after = avatar::captureJointCentres(fitted);
    ASSERT_TRUE(after);
    EXPECT_LT(((*after)[joint(name)] - *target).norm(), 1e-9);
    EXPECT_GT(((*after)[joint(name)] - (*centres)[joint(name)] - Vec3(0.015, 0, 0.01)).norm(), 0.005);
    auto skin = avatar::capturePositions(generic(), fitted);
    ASSERT_TRUE(skin);
    double worst = 0;
    for (std::size_t v = 0; v < skin->size(); ++v)
      worst = std::max(worst, ((*skin)[v] - (*before)[v]).norm());
    EXPECT_LT(worst, 1e-6);
    // The other joints did not move.
    for (std::size_t j = 0; j < after->size(); ++j)
      if (static_cast<int>(j) != joint(name)) {
        EXPECT_LT(((*after)[j] - (*centres)[j]).norm(), 1e-9) << j;
      }
  }
  EXPECT_FALSE(moveJointCentre(generic(), fitted, 0, Vec3::Zero()));
}

TEST(Post, ReorderRemovesSelfCrossing) {
  const std::size_t baseline = countCrossingContours(generic(), generic().skin.positions);
  avatar::FittedBody fitted = avatar::genericFitted(generic());
  const std::vector<std::uint32_t>& ring = generic().segments[*hanim::segmentIndex("l_thigh")].contours[4];
  std::swap(fitted.restPositions[ring[3]], fitted.restPositions[ring[9]]);
  ASSERT_GT(countCrossingContours(generic(), fitted.restPositions), baseline);
  PostOptions options;
  options.shoulderSpline = false;
  options.correctJoints = false;
  auto report = postProcess(generic(), nullptr, options, fitted);
  ASSERT_TRUE(report) << report.error().toString();
  EXPECT_GE(report->contoursReordered, 1u);
  EXPECT_EQ(report->contoursCrossingAfter, baseline);
  EXPECT_EQ(countCrossingContours(generic(), fitted.restPositions), baseline);
  EXPECT_LT((fitted.restPositions[ring[3]] - generic().skin.positions[ring[3]]).norm(), 1e-9);
  EXPECT_LT((fitted.restPositions[ring[9]] - generic().skin.positions[ring[9]]).norm(), 1e-9);
}

TEST(Post, SeamsStuckTopologyKeptWithScan) {
  avatar::FittedBody fitted = avatar::genericFitted(generic());
  fitted.provenance.assign(fitted.provenance.size(), avatar::Provenance::kScan);
  Mesh scan;
  scan.positions = generic().skin.positions;
  scan.triangles = generic().skin.triangles;
  for (Vec3& p : scan.positions)
    p *= 1.002;
  auto report = postProcess(generic(), &scan, fitted);
  ASSERT_TRUE(report) << report.error().toString();
  EXPECT_EQ(report->seamGapMax, 0.0);
  EXPECT_EQ(report->seamMismatches, 0u);
  EXPECT_GT(report->seamPairs, 100u);
  EXPECT_EQ(report->joints.size(), 4u);
  EXPECT_LT(report->skinDriftMax, 1e-6);
  EXPECT_GT(report->contoursProjected, 10u);
  auto mesh = avatar::captureMesh(generic(), fitted);
  ASSERT_TRUE(mesh);
  ASSERT_EQ(mesh->positions.size(), generic().skin.positions.size());
  ASSERT_EQ(mesh->triangles.size(), generic().skin.triangles.size());
  std::size_t flipped = 0;
  for (std::size_t t = 0; t < mesh->triangles.size(); ++t) {
    ASSERT_EQ(mesh->triangles[t], generic().skin.triangles[t]);
    if (triangleNormal(*mesh, t).dot(triangleNormal(generic().skin, t)) < 0) ++flipped;
  }
  EXPECT_EQ(flipped, 0u);
  EXPECT_TRUE(avatar::checkFitted(generic(), fitted));
}

// A scan that bulges between the skin's vertices: over every triangle a quadratic bump
// c (l1 l2 + l2 l3 + l3 l1) along the triangle's normal (the shape a smooth surface takes over a flat facet
// whose corners lie on it), subdivided 4 x 4. The skin's vertices lie on it, its facets c/4 inside on
// average: straddling moves the scan vertices out by 3/4 of the centroid's depth c/3, that is by c/4, so the
// facets lie on the scan on average.
TEST(Post, FacetsStraddleTheScanInsteadOfLyingInsideIt) {
  constexpr double c = 0.001;
  constexpr int k = 4;
  const Mesh& skin = generic().skin;
  Mesh scan;
  for (std::size_t t = 0; t < skin.triangles.size(); ++t) {
    const Tri& tri = skin.triangles[t];
    const Vec3 a = skin.positions[tri[0]], b = skin.positions[tri[1]], d = skin.positions[tri[2]];
    const Vec3 n = (b - a).cross(d - a).normalized();
    const std::uint32_t base = static_cast<std::uint32_t>(scan.positions.size());
    auto index = [&](int i, int j) {
      return base + static_cast<std::uint32_t>(i * (k + 1) - i * (i - 1) / 2 + j);
    };
    for (int i = 0; i <= k; ++i)
      for (int j = 0; i + j <= k; ++j) {
        const double l1 = double(i) / k, l2 = double(j) / k, l0 = 1 - l1 - l2;
        scan.positions.push_back(l0 * a + l1 * b + l2 * d + c * (l0 * l1 + l1 * l2 + l2 * l0) * n);
      }
    for (int i = 0; i < k; ++i)
      for (int j = 0; i + j < k; ++j) {
        scan.triangles.emplace_back(index(i, j), index(i + 1, j), index(i, j + 1));
        if (i + j + 1 < k) scan.triangles.emplace_back(index(i + 1, j), index(i + 1, j + 1), index(i, j + 1));
      }
  }
  auto index = refine::buildScanIndex(scan, {});
  ASSERT_TRUE(index) << index.error().toString();
  PostOptions only;  // straddling alone, so every move is its doing
  only.reorderContours = only.projectContours = only.shoulderSpline = only.correctJoints = false;
  only.floorContact = only.untangleRest = only.untangleMotion = false;
  avatar::FittedBody fitted = avatar::genericFitted(generic());
  fitted.provenance.assign(fitted.provenance.size(), avatar::Provenance::kScan);
  auto report = postProcess(generic(), &*index, only, fitted);
  ASSERT_TRUE(report) << report.error().toString();
  EXPECT_GT(report->verticesStraddled, skin.positions.size() / 2);
  EXPECT_NEAR(report->straddleMeanOffset, c / 4, 0.2 * c / 4);
  // Each straddled vertex moved out along its normal; the median by c/4.
  const std::vector<Vec3f> normals = computeVertexNormals(skin);
  std::vector<double> along;
  for (std::size_t v = 0; v < skin.positions.size(); ++v) {
    const Vec3 move = fitted.restPositions[v] - skin.positions[v];
    if (move.norm() > 0) along.push_back(move.dot(normals[v].cast<double>()));
  }
  ASSERT_FALSE(along.empty());
  std::nth_element(along.begin(), along.begin() + along.size() / 2, along.end());
  EXPECT_NEAR(along[along.size() / 2], c / 4, 0.1 * c / 4);
  // Skin not on the scan (photo shape) never moves; switched off, nothing moves.
  avatar::FittedBody photo = avatar::genericFitted(generic());
  photo.provenance.assign(photo.provenance.size(), avatar::Provenance::kPhoto);
  auto none = postProcess(generic(), &*index, only, photo);
  ASSERT_TRUE(none);
  EXPECT_EQ(none->verticesStraddled, 0u);
  only.straddleScan = false;
  avatar::FittedBody off = avatar::genericFitted(generic());
  off.provenance.assign(off.provenance.size(), avatar::Provenance::kScan);
  ASSERT_TRUE(postProcess(generic(), &*index, only, off));
  EXPECT_EQ(off.restPositions, skin.positions);
}

TEST(Post, SharedScanIndexGivesTheSameResult) {
  avatar::FittedBody a = avatar::genericFitted(generic());
  a.provenance.assign(a.provenance.size(), avatar::Provenance::kScan);
  avatar::FittedBody b = a;
  Mesh scan;
  scan.positions = generic().skin.positions;
  scan.triangles = generic().skin.triangles;
  for (Vec3& p : scan.positions)
    p *= 1.003;
  auto ra = postProcess(generic(), &scan, a);
  ASSERT_TRUE(ra) << ra.error().toString();
  auto index = refine::buildScanIndex(scan, {});
  ASSERT_TRUE(index);
  auto rb = postProcess(generic(), &*index, PostOptions{}, b);
  ASSERT_TRUE(rb) << rb.error().toString();
  EXPECT_EQ(ra->verticesReprojected, rb->verticesReprojected);
  EXPECT_GT(rb->verticesReprojected, 100u);
  double worst = 0;
  for (std::size_t v = 0; v < a.restPositions.size(); ++v)
    worst = std::max(worst, (a.restPositions[v] - b.restPositions[v]).norm());
  EXPECT_LT(worst, 1e-12);
  // An index that does not match its mesh is refused.
  const Mesh other;
  index->mesh = &other;
  EXPECT_FALSE(postProcess(generic(), &*index, PostOptions{}, b));
}

// Dents (25 mm inwards) the middle of the yoke columns that start on the left arm's boundary contour (the
// shoulder top) of the fitted body's rest skin; returns the dented vertices.
std::vector<std::uint32_t> dentShoulderTop(avatar::FittedBody& fitted) {
  const body::SkinSegment& yoke = generic().segments[*hanim::segmentIndex("t1")];
  const std::vector<std::uint32_t>& armRing =
      generic().segments[*hanim::segmentIndex("l_upperarm")].contours[0];
  const std::vector<std::uint32_t>& middle = yoke.contours[yoke.contours.size() / 2];
  const std::vector<Vec3f> normals = computeVertexNormals(generic().skin);
  std::vector<std::uint32_t> dented;
  for (std::size_t k = 0; k < middle.size(); ++k) {
    if (std::find(armRing.begin(), armRing.end(), yoke.contours[0][k]) == armRing.end()) continue;
    fitted.restPositions[middle[k]] -= 0.025 * normals[middle[k]].cast<double>();
    dented.push_back(middle[k]);
  }
  return dented;
}

TEST(Post, ShoulderSplineRepairsADent) {
  avatar::FittedBody fitted = avatar::genericFitted(generic());
  const std::vector<std::uint32_t> dented = dentShoulderTop(fitted);
  ASSERT_FALSE(dented.empty());
  PostOptions options;
  options.correctJoints = false;
  auto report = postProcess(generic(), nullptr, options, fitted);
  ASSERT_TRUE(report) << report.error().toString();
  EXPECT_GT(report->shoulderVerticesMoved, 0u);
  double worst = 0;
  for (std::uint32_t v : dented)
    worst = std::max(worst, (fitted.restPositions[v] - generic().skin.positions[v]).norm());
  EXPECT_LT(worst, 0.015);  // from 25 mm down to the spline's distance from the generic shoulder
}

// The spline stands in for the shoulder top where projection did not set it: a vertex projection landed on
// the scan stays on the scan however far it lies from the spline. On whole sessions the spline pulled such
// skin up to 21 mm off the scan (MakeHuman base: vertex 4570 1.8 -> 20.7 mm from it), the shoulder top 10 mm
// low, and truth -> avatar per area on male_heavy_short read 8.1 mm (7.5 with scan skin kept; docs/refine
// "Session 13"). The same dent as above: with provenance scan nothing moves; photo-set, it is repaired.
TEST(Post, ShoulderSplineLeavesScanSkinOnTheScan) {
  avatar::FittedBody fitted = avatar::genericFitted(generic());
  const std::vector<std::uint32_t> dented = dentShoulderTop(fitted);
  ASSERT_FALSE(dented.empty());
  PostOptions options;
  options.correctJoints = false;
  options.untangleRest = options.untangleMotion = false;  // the spline alone (untangling smooths a dent)
  options.relaxCrowding = false;                          // (and the relaxation evens its slivers out)
  for (const avatar::Provenance provenance : {avatar::Provenance::kScan, avatar::Provenance::kPhoto}) {
    avatar::FittedBody f = fitted;
    std::fill(f.provenance.begin(), f.provenance.end(), provenance);
    auto report = postProcess(generic(), nullptr, options, f);
    ASSERT_TRUE(report) << report.error().toString();
    double moved = 0;
    for (std::uint32_t v : dented)
      moved = std::max(moved, (f.restPositions[v] - fitted.restPositions[v]).norm());
    if (provenance == avatar::Provenance::kScan) {
      EXPECT_EQ(report->shoulderVerticesMoved, 0u);
      EXPECT_LT(moved, 1e-9);
    } else {
      EXPECT_GT(report->shoulderVerticesMoved, 0u);
      EXPECT_GT(moved, 0.01);
    }
  }
}

// Crowded skin (fitting/post/relax.cpp): vertices that landed close together on the scan leave slivers that
// fold as soon as the body bends (session 14: once refinement stopped sending the skin around slivers back to
// the photo shape, MakeHuman base's neck front folded 24 triangles in the salsa's worst frame, 19 with the
// relaxation; the six bodies' salsa triangle-frames 10,463 -> 7,764). Here a chest vertex slid 95 % of the
// way to a neighbour squeezes the triangles between them to slivers: relaxed, they are at least 2 mm high
// again, every moved vertex is still on the surface the skin had, and switched off nothing moves.
TEST(Post, CrowdedSkinIsEvenedOutAlongTheSurface) {
  const Mesh& skin = generic().skin;
  // The front-most vertex of the torso at chest height and its lowest neighbour.
  std::uint32_t v = 0;
  for (std::uint32_t i = 0; i < skin.positions.size(); ++i)
    if (std::abs(skin.positions[i].y() - 1.30) < 0.02 && std::abs(skin.positions[i].x() - 0.06) < 0.02 &&
        skin.positions[i].z() > skin.positions[v].z())
      v = i;
  const auto nb = refine::vertexNeighbours(skin.positions.size(), skin.triangles);
  ASSERT_GE(nb[v].size(), 4u);
  const std::uint32_t u = *std::min_element(
      nb[v].begin(), nb[v].end(),
      [&](std::uint32_t a, std::uint32_t b) { return skin.positions[a].y() < skin.positions[b].y(); });
  avatar::FittedBody fitted = avatar::genericFitted(generic());
  fitted.restPositions[v] += 0.95 * (skin.positions[u] - skin.positions[v]);
  PostOptions only;  // the relaxation alone
  only.reorderContours = only.projectContours = only.straddleScan = only.shoulderSpline = false;
  only.correctJoints = only.floorContact = only.crotchContact = only.untangleRest = only.untangleMotion =
      false;
  auto minAltitude = [&](const std::vector<Vec3>& p) {
    double lowest = 1;
    for (const Tri& t : skin.triangles) {
      if (t[0] != v && t[1] != v && t[2] != v) continue;
      const double longest =
          std::max({(p[t[1]] - p[t[0]]).norm(), (p[t[2]] - p[t[1]]).norm(), (p[t[0]] - p[t[2]]).norm()});
      lowest = std::min(lowest, (p[t[1]] - p[t[0]]).cross(p[t[2]] - p[t[0]]).norm() / longest);
    }
    return lowest;
  };
  ASSERT_LT(minAltitude(fitted.restPositions), 0.002);
  avatar::FittedBody relaxed = fitted;
  auto report = postProcess(generic(), nullptr, only, relaxed);
  ASSERT_TRUE(report) << report.error().toString();
  EXPECT_GT(report->crowdedBefore, 0u);
  EXPECT_LT(report->crowdedAfter, report->crowdedBefore);
  EXPECT_GT(report->crowdedVerticesRelaxed, 0u);
  EXPECT_GT(minAltitude(relaxed.restPositions), 0.002);
  Mesh crowdedSkin = skin;  // the surface the skin had: relaxing must not leave it
  crowdedSkin.positions = fitted.restPositions;
  auto surface = refine::buildScanIndex(crowdedSkin, {});
  ASSERT_TRUE(surface) << surface.error().toString();
  std::vector<Vec3f> moved;
  for (std::size_t i = 0; i < skin.positions.size(); ++i)
    if (relaxed.restPositions[i] != fitted.restPositions[i])
      moved.push_back(relaxed.restPositions[i].cast<float>());
  ASSERT_FALSE(moved.empty());
  std::vector<ClosestPoint> near(moved.size());
  surface->caster.closestPoints(moved, 0.05f, near);
  for (std::size_t i = 0; i < moved.size(); ++i) {
    ASSERT_TRUE(near[i].found());
    EXPECT_LT((near[i].point - moved[i]).norm(), 1e-5) << i;
  }
  only.relaxCrowding = false;
  avatar::FittedBody untouched = fitted;
  ASSERT_TRUE(postProcess(generic(), nullptr, only, untouched));
  for (std::size_t i = 0; i < skin.positions.size(); ++i)
    EXPECT_EQ(untouched.restPositions[i], fitted.restPositions[i]) << i;
}

// The crotch onto the scan's: the generic body's midline has two vertices 8-9 cm apart under the trunk, so
// projection cannot make its saddle dip to the visitor's (the MakeHuman averages' crotch stood 4-7 mm above
// the scan's, the inseam that long). A scan whose crotch lies 6 mm below the avatar's: the skin around the
// avatar's saddle comes down onto the scan's (within 1 mm, measured by the tape-measure definition); 6 mm
// above it (skin refinement left sagging: MakeHuman base leaning, 8 mm): it comes up onto it; 6 cm lower or 3
// cm higher (a saddle found through a hole, not a crotch): nothing moves.
TEST(Post, TheCrotchGoesOntoTheScans) {
  const Mesh& skin = generic().skin;
  const auto centres = avatar::captureJointCentres(avatar::genericFitted(generic()));
  ASSERT_TRUE(centres);
  const Vec3 mid = 0.5 * ((*centres)[joint("l_hip")] + (*centres)[joint("r_hip")]);
  const double minHeight = 0.3 * mid.y();
  auto own = measure::crotchSaddle(skin, mid.x(), mid.z(), minHeight);
  ASSERT_TRUE(own) << own.error().toString();
  PostOptions only;
  only.reorderContours = only.projectContours = only.straddleScan = only.shoulderSpline = false;
  only.correctJoints = only.floorContact = only.untangleRest = only.untangleMotion = false;
  for (const double shift : {-0.006, 0.006, -0.06, 0.03}) {
    Mesh scan = skin;
    for (Vec3& p : scan.positions) {
      const double above = p.y() - own->height;
      if (above < -0.01 || above > 0.06) continue;
      const double w = std::max(0.0, 1 - std::abs(p.x() - own->x) / 0.05) *
                       std::max(0.0, 1 - std::abs(p.z() - own->z) / 0.09) *
                       std::max(0.0, 1 - std::max(0.0, above) / 0.06);
      p.y() += shift * w;
    }
    auto target = measure::crotchSaddle(scan, mid.x(), mid.z(), minHeight);
    ASSERT_TRUE(target) << target.error().toString();
    avatar::FittedBody fitted = avatar::genericFitted(generic());
    auto index = refine::buildScanIndex(scan, {});
    ASSERT_TRUE(index) << index.error().toString();
    auto report = postProcess(generic(), &*index, only, fitted);
    ASSERT_TRUE(report) << report.error().toString();
    auto after = avatar::captureMesh(generic(), fitted);
    ASSERT_TRUE(after);
    auto crotch = measure::crotchSaddle(*after, mid.x(), mid.z(), minHeight);
    ASSERT_TRUE(crotch) << crotch.error().toString();
    if (std::abs(shift) < 0.01) {
      EXPECT_GT(std::abs(report->crotchAboveScanBefore), 0.004) << shift;
      EXPECT_GT(report->crotchVerticesMoved, 0u) << shift;
      EXPECT_LT(std::abs(crotch->height - target->height), 0.001)
          << shift << ": avatar " << crotch->height << " m, scan " << target->height << " m";
    } else {
      EXPECT_EQ(report->crotchVerticesMoved, 0u) << shift;
      EXPECT_NEAR(crotch->height, own->height, 1e-9) << shift;
    }
  }
}

TEST(Post, SunkSolesAreLiftedOntoTheFloorAndNothingElseMoves) {
  avatar::FittedBody fitted = avatar::genericFitted(generic());
  fitted.pose.rootTranslation = Vec3(0, -0.012, 0);  // the whole body 12 mm down: the soles under the floor
  auto before = avatar::capturePositions(generic(), fitted);
  ASSERT_TRUE(before);
  std::size_t below = 0;
  for (const Vec3& p : *before)
    below += p.y() < 0 ? 1 : 0;
  ASSERT_GT(below, 20u);
  PostOptions options;
  options.correctJoints = false;
  options.shoulderSpline = false;
  options.relaxCrowding = false;  // the sunk soles are crowded skin too
  auto report = postProcess(generic(), nullptr, options, fitted);
  ASSERT_TRUE(report) << report.error().toString();
  EXPECT_EQ(report->floorVerticesLifted, below);
  EXPECT_NEAR(report->floorMaxLift, 0.012, 1e-3);
  EXPECT_EQ(report->foldsUndone, 0u);
  auto after = avatar::capturePositions(generic(), fitted);
  ASSERT_TRUE(after);
  double lowest = 1e9, elsewhere = 0;
  for (std::size_t v = 0; v < after->size(); ++v) {
    lowest = std::min(lowest, (*after)[v].y());
    if ((*before)[v].y() >= 0) elsewhere = std::max(elsewhere, ((*after)[v] - (*before)[v]).norm());
  }
  EXPECT_GT(lowest, -1e-9) << "nothing is left under the floor";
  EXPECT_LT(elsewhere, 1e-9) << "skin above the floor does not move";
  // Off: the soles stay where they were.
  avatar::FittedBody kept = avatar::genericFitted(generic());
  kept.pose.rootTranslation = Vec3(0, -0.012, 0);
  options.floorContact = false;
  auto report2 = postProcess(generic(), nullptr, options, kept);
  ASSERT_TRUE(report2);
  EXPECT_EQ(report2->floorVerticesLifted, 0u);
}

// A bump 2 cm high on the front of the left thigh with skin slid over itself at its top (turned-over
// triangles in the default pose, as photo-cloning leaves at the nape or the instep): post-processing turns
// every triangle back, keeps the bump's height (the fold was sliding, not height) and moves nothing far off.
TEST(Post, TurnedOverRestTrianglesAreUntangledAndTheSkinKeepsItsHeight) {
  const body::GenericBody& g = generic();
  avatar::FittedBody fitted = avatar::genericFitted(g);
  const Vec3 centre(0.1, 0.65, 0.08);
  std::size_t top = 0;
  for (std::size_t v = 0; v < g.skin.positions.size(); ++v)
    if (g.regions[v] == body::Region::kSkin &&
        (g.skin.positions[v] - centre).norm() < (g.skin.positions[top] - centre).norm())
      top = v;
  const Vec3 apex = g.skin.positions[top];
  auto height = [&](std::size_t v) {
    return (fitted.restPositions[v] - g.skin.positions[v]).dot(g.skin.normals[v].cast<double>());
  };
  for (std::size_t v = 0; v < g.skin.positions.size(); ++v) {
    const double d = (g.skin.positions[v] - apex).norm();
    if (d < 0.05)
      fitted.restPositions[v] += 0.02 * std::pow(1 - d / 0.05, 2) * g.skin.normals[v].cast<double>();
  }
  // Slide the apex 2.5 edge lengths sideways over its neighbours.
  const std::vector<std::uint8_t> none =
      turnedTriangles(g.skin.triangles, g.skin.positions, fitted.restPositions);
  ASSERT_EQ(std::count(none.begin(), none.end(), 1), 0) << "the bump alone folds nothing";
  fitted.restPositions[top] += Vec3(0.025, 0, 0);
  const std::vector<std::uint8_t> folded =
      turnedTriangles(g.skin.triangles, g.skin.positions, fitted.restPositions);
  const auto turned = static_cast<std::size_t>(std::count(folded.begin(), folded.end(), 1));
  ASSERT_GT(turned, 0u);
  const std::vector<Vec3> before = fitted.restPositions;
  PostOptions options;
  options.correctJoints = false;
  options.shoulderSpline = false;
  auto report = postProcess(g, nullptr, options, fitted);
  ASSERT_TRUE(report) << report.error().toString();
  EXPECT_EQ(report->restFoldsBefore, turned);
  EXPECT_EQ(report->restFoldsAfter, 0u);
  EXPECT_GT(report->restVerticesUntangled, 0u);
  EXPECT_TRUE(report->warnings.empty()) << report->warnings.front();
  const std::vector<std::uint8_t> after =
      turnedTriangles(g.skin.triangles, g.skin.positions, fitted.restPositions);
  EXPECT_EQ(std::count(after.begin(), after.end(), 1), 0);
  EXPECT_GT(height(top), 0.017) << "the bump keeps its height where the skin was untangled";
  double far = 0;
  for (std::size_t v = 0; v < g.skin.positions.size(); ++v)
    if ((g.skin.positions[v] - apex).norm() > 0.12)
      far = std::max(far, (fitted.restPositions[v] - before[v]).norm());
  EXPECT_LT(far, 1e-12) << "skin away from the fold does not move";
  // Off: the fold stays.
  avatar::FittedBody kept = fitted;
  kept.restPositions = before;
  options.untangleRest = false;
  options.untangleMotion = false;
  auto off = postProcess(g, nullptr, options, kept);
  ASSERT_TRUE(off);
  const std::vector<std::uint8_t> still =
      turnedTriangles(g.skin.triangles, g.skin.positions, kept.restPositions);
  EXPECT_EQ(static_cast<std::size_t>(std::count(still.begin(), still.end(), 1)), turned);
}

// Skin squeezed together behind the left knee (nothing turned over standing, but the walk's knee bend
// folds it where the generic body does not fold): post-processing smooths it until the walk folds nothing;
// skin on the scan (here: below the knee) only slides along its surface, skin far from the knee stays.
TEST(Post, SkinTheWalkFoldsIsUntangledInMotion) {
  const body::GenericBody& g = generic();
  avatar::FittedBody fitted = avatar::genericFitted(g);
  const Vec3 knee = g.jointCentres[joint("l_knee")];
  for (std::size_t v = 0; v < g.skin.positions.size(); ++v) {
    const Vec3 p = g.skin.positions[v];
    const double dy = p.y() - knee.y();
    if (p.z() < knee.z() && std::abs(p.x() - knee.x()) < 0.08 && std::abs(dy) < 0.05)
      fitted.restPositions[v].y() = knee.y() + dy * (0.3 + 0.7 * std::abs(dy) / 0.05) * 0.4;
  }
  // The shin's skin is on the "scan".
  for (std::size_t v = 0; v < g.skin.positions.size(); ++v)
    if (g.skin.positions[v].y() < knee.y() - 0.01) fitted.provenance[v] = avatar::Provenance::kScan;
  const std::vector<std::uint8_t> rest =
      turnedTriangles(g.skin.triangles, g.skin.positions, fitted.restPositions);
  ASSERT_EQ(std::count(rest.begin(), rest.end(), 1), 0) << "nothing is turned over standing";
  const std::vector<Vec3> before = fitted.restPositions;
  PostOptions options;
  options.correctJoints = false;
  options.shoulderSpline = false;
  options.untangleMotion = false;
  avatar::FittedBody kept = fitted;
  auto off = postProcess(g, nullptr, options, kept);
  ASSERT_TRUE(off);
  EXPECT_EQ(off->motionFoldsBefore, 0u) << "not measured when off";
  options.untangleMotion = true;
  auto report = postProcess(g, nullptr, options, fitted);
  ASSERT_TRUE(report) << report.error().toString();
  EXPECT_GT(report->motionFoldsBefore, 5u) << "the squeezed skin folds when the knee bends";
  EXPECT_EQ(report->motionFoldsAfter, 0u);
  EXPECT_GT(report->motionVerticesUntangled, 0u);
  std::size_t changed = 0;  // every post step together moved these (the untangled ones among them)
  for (std::size_t v = 0; v < before.size(); ++v)
    changed += fitted.restPositions[v] != before[v] ? 1 : 0;
  EXPECT_LE(report->motionVerticesUntangled, changed)
      << "only vertices whose place changed count as untangled";
  const std::vector<std::uint8_t> now =
      turnedTriangles(g.skin.triangles, g.skin.positions, fitted.restPositions);
  EXPECT_EQ(std::count(now.begin(), now.end(), 1), 0) << "and nothing turns over standing";
  double slid = 0, offSurface = 0, far = 0;
  for (std::size_t v = 0; v < g.skin.positions.size(); ++v) {
    const Vec3 d = fitted.restPositions[v] - before[v];
    if (fitted.provenance[v] == avatar::Provenance::kScan) {
      slid = std::max(slid, d.norm());
      offSurface = std::max(offSurface, std::abs(d.dot(g.skin.normals[v].cast<double>())));
    }
    if ((g.skin.positions[v] - knee).norm() > 0.25) far = std::max(far, d.norm());
  }
  EXPECT_GT(slid, 0.001) << "skin on the scan slides to untangle";
  EXPECT_LT(offSurface, 0.0015) << "along its surface";
  EXPECT_EQ(far, 0.0) << "skin away from the knee stays";
}

}  // namespace
}  // namespace station::post
