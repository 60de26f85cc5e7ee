// The generic body: structure, closedness, contours, seams, weights, sites, regions, determinism.
#include "fitting/body/generic_body.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <map>
#include <set>

#include "fitting/body/body_internal.h"
#include "fitting/hanim/hanim.h"

namespace station::body {
namespace {

const GenericBody& body() {
  return buildGenericBody();
}

TEST(GenericBodyTest, VertexCountInRangeAndVersioned) {
  EXPECT_GE(body().skin.vertexCount(), 4000u);
  EXPECT_LE(body().skin.vertexCount(), 12000u);
  EXPECT_EQ(body().version, kGenericBodyVersion);
  EXPECT_EQ(body().grid.size(), body().skin.vertexCount());
  EXPECT_EQ(body().regions.size(), body().skin.vertexCount());
  EXPECT_EQ(body().weights.size(), body().skin.vertexCount());
  EXPECT_EQ(body().skin.uvs.size(), body().skin.vertexCount());
  EXPECT_EQ(body().cornerUvs.size(), 3 * body().skin.triangleCount());
  EXPECT_EQ(body().jointCentres.size(), 71u);
  EXPECT_EQ(body().segments.size(), 71u);
}

TEST(GenericBodyTest, DeterministicBytes) {
  const GenericBody a = makeGenericBody();
  const GenericBody& b = body();
  ASSERT_EQ(a.skin.positions.size(), b.skin.positions.size());
  ASSERT_EQ(a.skin.triangles.size(), b.skin.triangles.size());
  EXPECT_EQ(
      std::memcmp(a.skin.positions.data(), b.skin.positions.data(), a.skin.positions.size() * sizeof(Vec3)),
      0);
  EXPECT_EQ(
      std::memcmp(a.skin.triangles.data(), b.skin.triangles.data(), a.skin.triangles.size() * sizeof(Tri)),
      0);
  EXPECT_EQ(bodyStructureJson(a), bodyStructureJson(b));
}

TEST(GenericBodyTest, ClosedOrientedManifoldWithoutSelfIntersection) {
  const BodyCheckReport r = checkGenericBody(body());
  for (const std::string& p : r.problems)
    ADD_FAILURE() << p;
  EXPECT_EQ(r.boundaryEdges, 0u);
  EXPECT_EQ(r.nonManifoldEdges, 0u);
  EXPECT_EQ(r.misorientedEdges, 0u);
  EXPECT_EQ(r.components, 1u);
  EXPECT_GT(r.volume, 0.04);  // a 1.75 m adult encloses roughly 0.06-0.08 m^3
  EXPECT_LT(r.volume, 0.12);
  EXPECT_EQ(r.intersectingPairs, 0u);
  // Every vertex is used by some triangle (no isolated vertices).
  std::vector<int> used(body().skin.vertexCount(), 0);
  for (const Tri& t : body().skin.triangles)
    for (int c = 0; c < 3; ++c)
      used[t[c]] = 1;
  for (std::size_t v = 0; v < used.size(); ++v)
    EXPECT_EQ(used[v], 1) << "vertex " << v;
}

TEST(GenericBodyTest, SelfIntersectionTestFindsACrossing) {
  // Two triangles crossing each other must be found: the checker itself can fail.
  Mesh m;
  m.positions = {Vec3(0, 0, 0),        Vec3(1, 0, 0),       Vec3(0, 1, 0),
                 Vec3(0.2, 0.2, -0.5), Vec3(0.3, 0.2, 0.5), Vec3(0.2, 0.3, 0.5)};
  m.triangles = {Tri(0, 1, 2), Tri(3, 4, 5)};
  EXPECT_EQ(countSelfIntersections(m), 1u);
  m.positions[3].z() = 0.1;  // now entirely above the first triangle
  EXPECT_EQ(countSelfIntersections(m), 0u);
}

TEST(GenericBodyTest, ContoursHaveFixedCountsAndOneOrientation) {
  const auto& P = body().skin.positions;
  int skinned = 0;
  for (const SkinSegment& s : body().segments) {
    if (s.empty()) continue;
    ++skinned;
    ASSERT_GE(s.contours.size(), 2u) << hanim::joints()[s.joint].segment;
    const std::size_t n = s.contours.front().size();
    std::vector<Vec3> centroids;
    for (const auto& c : s.contours) {
      EXPECT_EQ(c.size(), n) << hanim::joints()[s.joint].segment;
      Vec3 g = Vec3::Zero();
      for (std::uint32_t v : c)
        g += P[v] / static_cast<double>(c.size());
      centroids.push_back(g);
    }
    for (std::size_t k = 0; k < s.contours.size(); ++k) {
      const auto& c = s.contours[k];
      Vec3 area = Vec3::Zero();
      for (std::size_t i = 0; i < c.size(); ++i)
        area += 0.5 * P[c[i]].cross(P[c[(i + 1) % c.size()]]);
      const Vec3 along = centroids[std::min(k + 1, s.contours.size() - 1)] - centroids[k > 0 ? k - 1 : 0];
      EXPECT_GT(area.dot(along.normalized()), 0.0) << hanim::joints()[s.joint].segment << " contour " << k
                                                   << ": signed area must be positive about the stack";
    }
  }
  EXPECT_GE(skinned, 40);
  // The branching contours have the documented sizes.
  EXPECT_EQ(body().segments[*hanim::segmentIndex("pelvis")].contours.front().size(), 48u);
  EXPECT_EQ(body().segments[*hanim::segmentIndex("l_thigh")].contours.front().size(), 28u);
  EXPECT_EQ(body().segments[*hanim::segmentIndex("r_upperarm")].contours.front().size(), 20u);
  EXPECT_EQ(body().segments[*hanim::segmentIndex("skull")].contours.front().size(), 72u);
  EXPECT_EQ(body().segments[*hanim::segmentIndex("l_index_distal")].contours.front().size(), 8u);
  // Caps close the head, fingers, thumbs and toes.
  EXPECT_EQ(body().segments[*hanim::segmentIndex("skull")].caps.size(), 1u);
  EXPECT_EQ(body().segments[*hanim::segmentIndex("r_thumb_distal")].caps.size(), 1u);
  EXPECT_EQ(body().segments[*hanim::segmentIndex("l_forefoot")].caps.size(), 1u);
}

TEST(GenericBodyTest, NeighbouringSegmentsShareTheirBoundaryContour) {
  const auto& segs = body().segments;
  auto shares = [&](const char* a, const char* b) {
    const SkinSegment& sa = segs[*hanim::segmentIndex(a)];
    const SkinSegment& sb = segs[*hanim::segmentIndex(b)];
    return sa.contours.back() == sb.contours.front();
  };
  EXPECT_TRUE(shares("pelvis", "l5"));
  EXPECT_TRUE(shares("l_thigh", "l_calf"));
  EXPECT_TRUE(shares("r_upperarm", "r_forearm"));
  EXPECT_TRUE(shares("c2", "skull"));
  EXPECT_TRUE(shares("l_index_middle", "l_index_distal"));
  // The thighs' first contours share the 3-point crotch bridge (and the pelvis' front/back points).
  const auto& lt = segs[*hanim::segmentIndex("l_thigh")].contours.front();
  const auto& rt = segs[*hanim::segmentIndex("r_thigh")].contours.front();
  std::set<std::uint32_t> common;
  for (std::uint32_t v : lt)
    if (std::find(rt.begin(), rt.end(), v) != rt.end()) common.insert(v);
  EXPECT_EQ(common.size(), 5u);
}

TEST(GenericBodyTest, SeamTableIsConsistent) {
  const auto& P = body().skin.positions;
  ASSERT_FALSE(body().seams.empty());
  std::set<std::pair<int, int>> pairs;
  for (const SeamPair& s : body().seams) {
    const auto& a = body().segments[s.segmentA].vertices;
    const auto& b = body().segments[s.segmentB].vertices;
    ASSERT_LT(s.localA, a.size());
    ASSERT_LT(s.localB, b.size());
    EXPECT_EQ(a[s.localA], s.vertex);
    EXPECT_EQ(b[s.localB], s.vertex);
    EXPECT_EQ(P[a[s.localA]], P[b[s.localB]]);
    pairs.insert({std::min(s.segmentA, s.segmentB), std::max(s.segmentA, s.segmentB)});
  }
  // Every contour vertex that appears in two segments is in the table.
  std::map<std::uint32_t, std::set<int>> owners;
  for (const SkinSegment& s : body().segments)
    for (std::uint32_t v : s.vertices)
      owners[v].insert(s.joint);
  std::size_t expected = 0;
  for (const auto& [v, o] : owners)
    expected += o.size() * (o.size() - 1) / 2;
  EXPECT_EQ(body().seams.size(), expected);
  EXPECT_TRUE(pairs.count({*hanim::segmentIndex("pelvis"), *hanim::segmentIndex("l_thigh")}));
  EXPECT_TRUE(pairs.count({*hanim::segmentIndex("l_thigh"), *hanim::segmentIndex("r_thigh")}));
  EXPECT_TRUE(pairs.count({*hanim::segmentIndex("t6"), *hanim::segmentIndex("l_upperarm")}));
  // Exports duplicate seam vertices per segment; welding them back gives the flat skin again.
  std::size_t perSegment = 0;
  for (const SkinSegment& s : body().segments)
    perSegment += s.vertices.size();
  std::set<std::uint32_t> welded;
  for (const SkinSegment& s : body().segments)
    welded.insert(s.vertices.begin(), s.vertices.end());
  EXPECT_GT(perSegment, welded.size());
  EXPECT_EQ(welded.size(), body().skin.vertexCount());
}

TEST(GenericBodyTest, WeightsAreValidAndOnOwnOrNeighbouringJoints) {
  for (std::size_t v = 0; v < body().weights.size(); ++v) {
    const SkinWeights& w = body().weights[v];
    float sum = 0;
    int used = 0;
    bool related = false;
    const int own = body().grid[v].segment;
    for (int i = 0; i < kMaxInfluences; ++i) {
      if (w.joints[i] < 0) continue;
      ++used;
      sum += w.weights[i];
      const int j = w.joints[i];
      related = related || j == own || body().jointParents[j] == own || body().jointParents[own] == j;
    }
    ASSERT_GE(used, 1) << v;
    ASSERT_LE(used, 4) << v;
    EXPECT_NEAR(sum, 1.0f, 1e-5f) << v;
    EXPECT_TRUE(related) << "vertex " << v << " of " << hanim::joints()[own].segment;
  }
}

TEST(GenericBodyTest, WeightsAreSmoothAcrossJoints) {
  double worst = 0;
  std::size_t acrossJoints = 0;
  for (const auto& [a, b] : detail::uniqueEdges(body().skin)) {
    std::map<int, double> wa, wb;
    for (int i = 0; i < kMaxInfluences; ++i) {
      if (body().weights[a].joints[i] >= 0) wa[body().weights[a].joints[i]] = body().weights[a].weights[i];
      if (body().weights[b].joints[i] >= 0) wb[body().weights[b].joints[i]] = body().weights[b].weights[i];
    }
    if (body().grid[a].segment != body().grid[b].segment) ++acrossJoints;
    std::set<int> joints;
    for (const auto& [j, w] : wa)
      joints.insert(j);
    for (const auto& [j, w] : wb)
      joints.insert(j);
    for (int j : joints)
      worst = std::max(worst, std::abs((wa.count(j) ? wa[j] : 0.0) - (wb.count(j) ? wb[j] : 0.0)));
  }
  EXPECT_GT(acrossJoints, 1000u);
  EXPECT_LT(worst, 0.5) << "largest weight change along one skin edge";
  // Mid-way along the knee the thigh and calf share the vertex; far from it one joint dominates.
  const int knee = *hanim::jointIndex("l_knee"), hip = *hanim::jointIndex("l_hip");
  const auto& kneeRing = body().segments[knee].contours.front();
  for (std::uint32_t v : kneeRing) {
    double wk = 0, wh = 0;
    for (int i = 0; i < kMaxInfluences; ++i) {
      if (body().weights[v].joints[i] == knee) wk = body().weights[v].weights[i];
      if (body().weights[v].joints[i] == hip) wh = body().weights[v].weights[i];
    }
    EXPECT_GT(wk, 0.2) << v;
    EXPECT_GT(wh, 0.2) << v;
  }
}

TEST(GenericBodyTest, RequiredSitesLieOnTheSkinNearTheirDefaults) {
  ASSERT_EQ(body().sites.size(), hanim::sites().size());
  const auto& P = body().skin.positions;
  for (const char* name : {"skull_tip",
                           "sellion",
                           "supramenton",
                           "menton",
                           "l_acromion",
                           "r_acromion",
                           "l_axilla_ant",
                           "l_axilla_post",
                           "r_axilla_ant",
                           "r_axilla_post",
                           "l_thelion",
                           "r_thelion",
                           "navel",
                           "waist_preferred_post",
                           "crotch",
                           "l_trochanterion",
                           "r_trochanterion",
                           "l_knee_crease",
                           "r_knee_crease",
                           "l_lateral_malleolus",
                           "l_medial_malleolus",
                           "r_lateral_malleolus",
                           "r_medial_malleolus",
                           "l_radial_styloid",
                           "l_ulnar_styloid",
                           "r_radial_styloid",
                           "r_ulnar_styloid",
                           "l_thumb_distal_tip",
                           "l_index_distal_tip",
                           "l_middle_distal_tip",
                           "l_ring_distal_tip",
                           "l_pinky_distal_tip",
                           "r_thumb_distal_tip",
                           "r_index_distal_tip",
                           "r_middle_distal_tip",
                           "r_ring_distal_tip",
                           "r_pinky_distal_tip",
                           "l_calcaneous_post",
                           "r_calcaneous_post",
                           "l_forefoot_tip",
                           "r_forefoot_tip"}) {
    const int i = *hanim::siteIndex(name);
    const BodySite& s = body().sites[i];
    const Tri& t = body().skin.triangles[s.triangle];
    const Vec3 onSkin =
        s.barycentric.x() * P[t[0]] + s.barycentric.y() * P[t[1]] + s.barycentric.z() * P[t[2]];
    EXPECT_LT((onSkin - s.position).norm(), 1e-9) << name;
    EXPECT_NEAR(s.barycentric.sum(), 1.0, 1e-9) << name;
    EXPECT_LT((s.position - hanim::sites()[i].position).norm(), 0.025)
        << name << " is too far from its default";
  }
}

TEST(GenericBodyTest, StandsOnTheFloorAtTheDefaultHeight) {
  const Eigen::AlignedBox3d box = boundingBox(body().skin);
  EXPECT_NEAR(box.max().y(), 1.7504, 0.002);
  EXPECT_NEAR(box.min().y(), 0.0, 0.004);
  EXPECT_NEAR(box.max().x(), -box.min().x(), 1e-9);  // symmetric
  EXPECT_GT(box.sizes().x(), 0.42);                  // arms at the sides, not merged into the torso
  EXPECT_LT(box.sizes().x(), 0.60);
}

TEST(GenericBodyTest, RegionsAreLabelled) {
  std::map<Region, std::size_t> count;
  for (std::size_t v = 0; v < body().regions.size(); ++v) {
    const Region r = body().regions[v];
    ++count[r];
    const std::string_view seg = hanim::joints()[body().grid[v].segment].segment;
    if (seg == "l_hand" || seg == "r_index_distal" || seg == "l_thumb_proximal") {
      EXPECT_EQ(r, Region::kHand) << v;
    }
    if (seg == "l_forefoot" || seg == "r_hindfoot") {
      EXPECT_EQ(r, Region::kFoot) << v;
    }
    if (r == Region::kEye || r == Region::kNose || r == Region::kMouth || r == Region::kEar) {
      EXPECT_EQ(seg, "skull");
    }
  }
  for (Region r : {Region::kEye, Region::kNose, Region::kMouth, Region::kEar})
    EXPECT_GE(count[r], 10u) << regionName(r);
  EXPECT_GT(count[Region::kSkin], body().skin.vertexCount() / 2);
  EXPECT_TRUE(isFeatureSuperior(Region::kHand));
  EXPECT_FALSE(isFeatureSuperior(Region::kSkin));
  // Both eyes and both ears are marked.
  const auto& P = body().skin.positions;
  bool leftEye = false, rightEye = false, leftEar = false, rightEar = false;
  for (std::size_t v = 0; v < P.size(); ++v) {
    if (body().regions[v] == Region::kEye) (P[v].x() > 0 ? leftEye : rightEye) = true;
    if (body().regions[v] == Region::kEar) (P[v].x() > 0 ? leftEar : rightEar) = true;
  }
  EXPECT_TRUE(leftEye && rightEye && leftEar && rightEar);
}

TEST(GenericBodyTest, UvsAreInsideTheirSegmentRectangles) {
  for (const SkinSegment& s : body().segments) {
    if (s.empty()) continue;
    const Eigen::AlignedBox2f r = body().atlasRects[s.joint];
    ASSERT_FALSE(r.isEmpty());
    EXPECT_GE(r.min().minCoeff(), 0.0f);
    EXPECT_LE(r.max().maxCoeff(), 1.0f);
    for (std::uint32_t t : s.triangles)
      for (int c = 0; c < 3; ++c) {
        const Vec2f uv = body().cornerUvs[3 * t + c];
        EXPECT_TRUE(r.contains(uv)) << hanim::joints()[s.joint].segment;
      }
    for (const SkinSegment& o : body().segments)
      if (!o.empty() && o.joint < s.joint) {
        EXPECT_FALSE(r.intersects(body().atlasRects[o.joint])) << "atlas rectangles overlap";
      }
  }
}

TEST(GenericBodyTest, StructureJsonDescribesTheBody) {
  const std::string json = bodyStructureJson(body());
  EXPECT_NE(json.find("\"generic_body_version\": " + std::to_string(kGenericBodyVersion)), std::string::npos);
  EXPECT_NE(json.find("\"l_radiocarpal\""), std::string::npos);
  EXPECT_NE(json.find("\"skull_tip\""), std::string::npos);
  EXPECT_NE(json.find("\"seams\""), std::string::npos);
}

}  // namespace
}  // namespace station::body
