// The LOA-1 bend requirement on the generic body: bending any LOA-1 joint by 90 degrees leaves no flipped
// triangle and loses at most 10% of the local volume, with LBS (what the exports' viewers use) and DQS; and
// the salsa clip (flipped triangles kept within a budget: the requirement of none is not met yet).

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <ostream>
#include <set>
#include <span>
#include <string>

#include "core/mesh.h"
#include "fitting/animation/bvh.h"
#include "fitting/animation/motion.h"
#include "fitting/animation/retarget.h"
#include "fitting/animation/skeleton.h"
#include "fitting/animation/skinning.h"
#include "fitting/body/generic_body.h"
#include "fitting/hanim/hanim.h"
#include "tests/support/test_data.h"

namespace station::animation {
namespace {

constexpr double kDeg = M_PI / 180.0;

std::vector<SkinInfluence> influencesOf(const body::GenericBody& b) {
  std::vector<SkinInfluence> out(b.weights.size());
  for (std::size_t v = 0; v < b.weights.size(); ++v) {
    for (int k = 0; k < body::kMaxInfluences; ++k) {
      if (b.weights[v].joints[k] < 0) continue;
      out[v].joints[k] = static_cast<std::uint16_t>(b.weights[v].joints[k]);
      out[v].weights[k] = b.weights[v].weights[k];
    }
  }
  return out;
}

// Volume of the union of some triangles, closed by a fan to each boundary loop's centroid.
double closedVolume(const Mesh& mesh, const std::vector<std::uint32_t>& tris) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed;
  for (std::uint32_t t : tris) {
    for (int k = 0; k < 3; ++k)
      directed[{mesh.triangles[t][k], mesh.triangles[t][(k + 1) % 3]}]++;
  }
  // Boundary edges: directed edges whose reverse is absent. next[a] = b along the boundary.
  std::map<std::uint32_t, std::uint32_t> next;
  for (const auto& [e, n] : directed) {
    if (!directed.count({e.second, e.first})) next[e.first] = e.second;
  }
  double volume = 0;
  auto tet = [](const Vec3& a, const Vec3& b, const Vec3& c) { return a.dot(b.cross(c)) / 6.0; };
  for (std::uint32_t t : tris) {
    volume += tet(mesh.positions[mesh.triangles[t][0]], mesh.positions[mesh.triangles[t][1]],
                  mesh.positions[mesh.triangles[t][2]]);
  }
  std::set<std::uint32_t> seen;
  for (const auto& [start, unused] : next) {
    if (seen.count(start)) continue;
    std::vector<std::uint32_t> loop;
    for (std::uint32_t v = start; !seen.count(v) && next.count(v); v = next[v]) {
      seen.insert(v);
      loop.push_back(v);
    }
    Vec3 centroid = Vec3::Zero();
    for (std::uint32_t v : loop)
      centroid += mesh.positions[v];
    centroid /= static_cast<double>(loop.size());
    for (std::size_t i = 0; i < loop.size(); ++i) {
      const std::uint32_t a = loop[i], b = loop[(i + 1) % loop.size()];
      volume += tet(mesh.positions[b], mesh.positions[a], centroid);
    }
  }
  return volume;
}

// Flipped triangles: the posed normal more than 90 degrees from the rest normal turned by the triangle's own
// blend of its joints' rotations (a fold, not a turn of the limb).
std::size_t countFlipped(const body::GenericBody& b, const std::vector<SkinInfluence>& influences,
                         const Mesh& posed, std::span<const Eigen::Isometry3d> world,
                         std::span<const Eigen::Vector3d> centres) {
  std::vector<Eigen::Vector4d> jointQ;
  for (const auto& t : skinningTransforms(world, centres)) {
    Eigen::Vector4d q = Eigen::Quaterniond(t.linear()).coeffs();
    jointQ.push_back(q[3] < 0 ? Eigen::Vector4d(-q) : q);
  }
  std::size_t flipped = 0;
  for (std::size_t t = 0; t < b.skin.triangles.size(); ++t) {
    Eigen::Vector4d q = Eigen::Vector4d::Zero();
    for (int k = 0; k < 3; ++k) {
      const SkinInfluence& inf = influences[b.skin.triangles[t][k]];
      for (int m = 0; m < 4; ++m) {
        if (inf.weights[m] > 0) q += inf.weights[m] * jointQ[inf.joints[m]];
      }
    }
    q.normalize();
    const Eigen::Quaterniond qb(q[3], q[0], q[1], q[2]);
    if (triangleNormal(posed, t).dot(qb * triangleNormal(b.skin, t)) <= 0) ++flipped;
  }
  return flipped;
}

struct BendCase {
  const char* joint;
  Eigen::Vector3d axis;  // rotation axis in the default pose (H-Anim frame)
  double degrees;        // anatomical direction: flexion, abduction, forward bend
  const char* what;
};

void PrintTo(const BendCase& c, std::ostream* os) {
  *os << c.joint << " " << c.what;
}

// Flipped triangles: see countFlipped. Volume loss: change of the closed skin's volume over the volume of the
// segments holding vertices the bent joint influences (every other part moves rigidly).
struct BendResult {
  std::size_t flipped = 0;
  double loss = 0;
  double localVolume = 0;
};

BendResult bend(const BendCase& c, SkinningMethod method) {
  const body::GenericBody& b = body::buildGenericBody();
  const Skeleton skeleton = hanimSkeletonWithCentres(b.jointCentres);
  const std::vector<SkinInfluence> influences = influencesOf(b);
  const SkinBinding binding{b.skin.positions, b.skin.normals, influences, skeleton.centres};
  const std::size_t j = *skeleton.find(c.joint);
  Pose pose = identityPose(skeleton);
  pose.rotations[j] = Eigen::Quaterniond(Eigen::AngleAxisd(c.degrees * kDeg, c.axis));
  const auto world = *evaluatePose(skeleton, pose);
  std::set<int> segments;
  for (std::size_t v = 0; v < influences.size(); ++v) {
    for (int k = 0; k < 4; ++k) {
      if (influences[v].weights[k] > 0 && influences[v].joints[k] == j) segments.insert(b.grid[v].segment);
    }
  }
  std::vector<std::uint32_t> tris;
  for (std::size_t t = 0; t < b.triangleSegment.size(); ++t) {
    if (segments.count(b.triangleSegment[t])) tris.push_back(static_cast<std::uint32_t>(t));
  }
  BendResult r;
  r.localVolume = closedVolume(b.skin, tris);
  SkinnedVertices out;
  EXPECT_TRUE(skin(binding, world, method, out));
  Mesh posed = b.skin;
  posed.positions = out.positions;
  r.loss = (signedVolume(b.skin) - signedVolume(posed)) / r.localVolume;
  r.flipped = countFlipped(b, influences, posed, world, skeleton.centres);
  return r;
}

class GenericBodyBend : public ::testing::TestWithParam<BendCase> {};

// Linear blend skinning is what the exports use (glTF, X3D viewers), so the requirement is checked on it.
TEST_P(GenericBodyBend, NinetyDegreesKeepsTrianglesAndLocalVolume) {
  const BendCase& c = GetParam();
  const BendResult lbs = bend(c, SkinningMethod::kLinear);
  const BendResult dqs = bend(c, SkinningMethod::kDualQuaternion);
  RecordProperty("lbs_flipped", static_cast<int>(lbs.flipped));
  RecordProperty("lbs_loss_percent", std::to_string(100 * lbs.loss));
  RecordProperty("dqs_flipped", static_cast<int>(dqs.flipped));
  RecordProperty("dqs_loss_percent", std::to_string(100 * dqs.loss));
  SCOPED_TRACE(std::string(c.joint) + " " + c.what + ": local volume " +
               std::to_string(lbs.localVolume * 1e3) + " litres; LBS " + std::to_string(lbs.flipped) +
               " flipped, loss " + std::to_string(100 * lbs.loss) + "%; DQS " + std::to_string(dqs.flipped) +
               " flipped, loss " + std::to_string(100 * dqs.loss) + "%");
  // One line per bend so a weight change shows its effect on every joint, passing or not.
  std::printf(
      "bend %-12s %-20s LBS %3zu flipped, loss %6.2f%% | DQS %3zu flipped, loss %6.2f%% (local %.2f l)\n",
      c.joint, c.what, lbs.flipped, 100 * lbs.loss, dqs.flipped, 100 * dqs.loss, lbs.localVolume * 1e3);
  EXPECT_EQ(lbs.flipped, 0u);
  EXPECT_LE(lbs.loss, 0.10);
  EXPECT_GE(lbs.loss, -0.10);
  EXPECT_LE(std::abs(dqs.loss), 0.10);  // the exports' option keeps volume too (not flips: see below)
}

// The salsa clip (CMU 60_12, retargeted at 15 fps, every other frame of the exports' 30) played with LBS:
// flipped triangles summed over all frames (see kFlipBudget: the requirement of none is not met yet).
TEST(GenericBodyMotion, SalsaFlippedTrianglesStayWithinBudget) {
  STATION_REQUIRE_SHARED(path, "motion/cmu/cmu_60_12_salsa_lead_scaled.bvh");
  const body::GenericBody& b = body::buildGenericBody();
  const Skeleton skeleton = hanimSkeletonWithCentres(b.jointCentres);
  const Result<Bvh> bvh = loadBvh(path);
  ASSERT_TRUE(bvh) << bvh.error().toString();
  RetargetOptions options;
  options.fps = 15;  // every other frame of the 30 fps export: keeps the test under 20 s with ASan
  const Result<RetargetResult> clip = retargetBvh(*bvh, options, skeleton);
  ASSERT_TRUE(clip) << clip.error().toString();
  const Motion& motion = clip->motion;
  ASSERT_GT(motion.frameCount, 100u);
  ASSERT_EQ(motion.joints.size(), skeleton.size());
  const std::vector<SkinInfluence> influences = influencesOf(b);
  const SkinBinding binding{b.skin.positions, b.skin.normals, influences, skeleton.centres};
  std::vector<Eigen::Isometry3d> world;
  SkinnedVertices out;
  Mesh posed = b.skin;
  std::size_t worstFrame = 0, worstFlipped = 0, total = 0;
  for (std::size_t f = 0; f < motion.frameCount; ++f) {
    evaluatePose(skeleton, motion.frame(f), motion.rootTranslation[f], world);
    ASSERT_TRUE(skin(binding, world, SkinningMethod::kLinear, out));
    posed.positions = out.positions;
    const std::size_t flipped = countFlipped(b, influences, posed, world, skeleton.centres);
    total += flipped;
    if (flipped > worstFlipped) {
      worstFlipped = flipped;
      worstFrame = f;
    }
  }
  std::printf("salsa: %zu frames, %zu flipped triangles in all, worst frame %zu with %zu\n",
              motion.frameCount, total, worstFrame, worstFlipped);
  // The requirement is 0 and is NOT met yet: the retargeted clip reaches 157 degrees at the elbows, 114 at
  // the wrists and 85 over vt6+vc4+skullbase, and LBS folds the elbow crease, the wrist and the skin under
  // the chin there. Until weights (or DQS in the exports) fix that, the count must not grow: at 15 fps
  // generic body v1 folded 7691 triangle-frames (worst frame 1473), v2 folds 6240 (worst 1033); with the
  // fingers keeping the generic hand shape (retarget) 5080, v3 (trunk pivots) 5274 (worst 1039), the
  // wrist's twist shared with the elbow 4598, the spine keeping its curve 3251 (worst 482), the shoulder's
  // twist shared with the elbow 2601, the head turning mostly at vc2 2265 (worst frame 177).
  constexpr std::size_t kFlipBudget = 2300;
  EXPECT_LE(total, kFlipBudget) << "worst frame " << worstFrame << " (" << worstFrame / motion.fps
                                << " s) with " << worstFlipped << " flipped triangles";
}

const Eigen::Vector3d kX = Eigen::Vector3d::UnitX();
const Eigen::Vector3d kZ = Eigen::Vector3d::UnitZ();

// Every LOA-1 joint but the root (whose rotation moves the whole body rigidly), in its anatomical directions.
INSTANTIATE_TEST_SUITE_P(
    Loa1, GenericBodyBend,
    ::testing::Values(
        BendCase{"sacroiliac", kX, 90, "pelvis tilt"}, BendCase{"l_hip", kX, -90, "flexion"},
        BendCase{"l_hip", kZ, 90, "abduction"}, BendCase{"r_hip", kX, -90, "flexion"},
        BendCase{"r_hip", kZ, -90, "abduction"}, BendCase{"l_knee", kX, 90, "flexion"},
        BendCase{"r_knee", kX, 90, "flexion"}, BendCase{"l_ankle", kX, 90, "plantarflexion"},
        BendCase{"r_ankle", kX, 90, "plantarflexion"}, BendCase{"l_midtarsal", kX, -90, "toe extension"},
        BendCase{"r_midtarsal", kX, -90, "toe extension"}, BendCase{"vl5", kX, 90, "forward bend"},
        BendCase{"skullbase", kX, 90, "nod"}, BendCase{"l_shoulder", kZ, 90, "abduction"},
        BendCase{"l_shoulder", kX, -90, "flexion"}, BendCase{"r_shoulder", kZ, -90, "abduction"},
        BendCase{"r_shoulder", kX, -90, "flexion"}, BendCase{"l_elbow", kX, -90, "flexion"},
        BendCase{"r_elbow", kX, -90, "flexion"}, BendCase{"l_wrist", kX, -90, "flexion"},
        BendCase{"l_wrist", kZ, 90, "radial deviation"}, BendCase{"r_wrist", kX, -90, "flexion"},
        BendCase{"r_wrist", kZ, -90, "radial deviation"}));

}  // namespace
}  // namespace station::animation
