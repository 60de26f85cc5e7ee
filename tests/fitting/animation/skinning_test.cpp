// Skinning: LBS and DQS on test cylinders with a joint; identity, locality, normals, bends and twists.

#include "fitting/animation/skinning.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/mesh.h"
#include "fitting/animation/skeleton.h"

namespace station::animation {
namespace {

constexpr double kDeg = M_PI / 180.0;

// A closed cylinder along -Y from the root joint at (0, top, 0) through a joint at (0, top - length/2, 0),
// with skin weights blending linearly-smoothed over +-blendHalfWidth around the joint.
struct JointCylinder {
  Skeleton skeleton;
  Mesh mesh;
  std::vector<SkinInfluence> influences;
  double radius = 0;
  double jointY = 0;
  double blendHalfWidth = 0;
  int sides = 0;
};

double smoothstep(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

JointCylinder makeCylinder(double radius, double length, double blendHalfWidth, int sides = 48,
                           int rings = 161) {
  JointCylinder c;
  c.radius = radius;
  c.blendHalfWidth = blendHalfWidth;
  c.sides = sides;
  const double top = 1.0;
  c.jointY = top - length / 2;
  c.skeleton.names = {"upper", "lower"};
  c.skeleton.parents = {-1, 0};
  c.skeleton.centres = {Eigen::Vector3d(0, top, 0), Eigen::Vector3d(0, c.jointY, 0)};
  auto weightLower = [&](double y) {
    return smoothstep((c.jointY + blendHalfWidth - y) / (2 * blendHalfWidth));
  };
  for (int r = 0; r < rings; ++r) {
    const double y = top - length * r / (rings - 1);
    for (int s = 0; s < sides; ++s) {
      const double a = 2 * M_PI * s / sides;
      c.mesh.positions.emplace_back(radius * std::cos(a), y, radius * std::sin(a));
    }
  }
  const auto topCentre = static_cast<std::uint32_t>(c.mesh.positions.size());
  c.mesh.positions.emplace_back(0, top, 0);
  const auto bottomCentre = static_cast<std::uint32_t>(c.mesh.positions.size());
  c.mesh.positions.emplace_back(0, top - length, 0);
  auto idx = [&](int r, int s) { return static_cast<std::uint32_t>(r * sides + (s % sides)); };
  // Rings go down (-Y) and around from +X toward +Z: (down, around) points inward, so (around, down) is
  // outward.
  for (int r = 0; r + 1 < rings; ++r) {
    for (int s = 0; s < sides; ++s) {
      c.mesh.triangles.emplace_back(idx(r, s), idx(r, s + 1), idx(r + 1, s));
      c.mesh.triangles.emplace_back(idx(r, s + 1), idx(r + 1, s + 1), idx(r + 1, s));
    }
  }
  for (int s = 0; s < sides; ++s) {
    c.mesh.triangles.emplace_back(topCentre, idx(0, s + 1), idx(0, s));
    c.mesh.triangles.emplace_back(bottomCentre, idx(rings - 1, s), idx(rings - 1, s + 1));
  }
  c.mesh.normals = computeVertexNormals(c.mesh);
  for (const Eigen::Vector3d& p : c.mesh.positions) {
    const double w = weightLower(p.y());
    SkinInfluence inf;
    inf.joints = {0, 1, 0, 0};
    inf.weights = {static_cast<float>(1 - w), static_cast<float>(w), 0, 0};
    c.influences.push_back(inf);
  }
  return c;
}

SkinBinding bindingOf(const JointCylinder& c) {
  return SkinBinding{c.mesh.positions, c.mesh.normals, c.influences, c.skeleton.centres};
}

std::vector<Eigen::Isometry3d> poseOf(const Skeleton& s, const std::vector<Eigen::Quaterniond>& rotations) {
  std::vector<Eigen::Isometry3d> world;
  evaluatePose(s, rotations, Eigen::Vector3d::Zero(), world);
  return world;
}

Mesh posedMesh(const JointCylinder& c, const SkinnedVertices& v) {
  Mesh m = c.mesh;
  m.positions = v.positions;
  return m;
}

// Triangles whose posed normal points more than 90 degrees away from the rest normal turned by the triangle's
// own blend of the two joint rotations (slerp by its mean weight): the skin folded over itself there.
std::size_t flippedTriangles(const JointCylinder& c, const std::vector<Eigen::Isometry3d>& world,
                             const SkinnedVertices& v) {
  const auto s = skinningTransforms(world, c.skeleton.centres);
  const Eigen::Quaterniond q0(s[0].rotation()), q1(s[1].rotation());
  const Mesh posed = posedMesh(c, v);
  std::size_t flipped = 0;
  for (std::size_t t = 0; t < c.mesh.triangles.size(); ++t) {
    double wLower = 0;
    for (int k = 0; k < 3; ++k)
      wLower += c.influences[c.mesh.triangles[t][k]].weights[1] / 3.0;
    const Eigen::Vector3d expected = q0.slerp(wLower, q1) * triangleNormal(c.mesh, t);
    if (triangleNormal(posed, t).dot(expected) <= 0) ++flipped;
  }
  return flipped;
}

// Volume lost around the joint as a fraction of the rest volume of the zone within +-halfLength of the joint
// centre along the bone. The rigid parts keep their volume, so the change of the closed mesh's volume is the
// change near the joint.
double localVolumeLoss(const JointCylinder& c, const SkinnedVertices& v, double halfLength) {
  const double restVolume = signedVolume(c.mesh);
  const double posedVolume = signedVolume(posedMesh(c, v));
  const double section = 0.5 * c.sides * c.radius * c.radius * std::sin(2 * M_PI / c.sides);
  return (restVolume - posedVolume) / (section * 2 * halfLength);
}

TEST(Skinning, IdentityPoseReturnsRestPositionsExactly) {
  const JointCylinder c = makeCylinder(0.05, 0.6, 0.05);
  const auto world = poseOf(c.skeleton, {Eigen::Quaterniond::Identity(), Eigen::Quaterniond::Identity()});
  for (SkinningMethod method : {SkinningMethod::kLinear, SkinningMethod::kDualQuaternion}) {
    SkinnedVertices out;
    ASSERT_TRUE(skin(bindingOf(c), world, method, out));
    ASSERT_EQ(out.positions.size(), c.mesh.positions.size());
    for (std::size_t i = 0; i < out.positions.size(); ++i) {
      ASSERT_EQ(out.positions[i], c.mesh.positions[i]) << "vertex " << i;
      ASSERT_LT((out.normals[i] - c.mesh.normals[i]).norm(), 1e-6f) << "vertex " << i;
    }
  }
}

TEST(Skinning, IdentityOnTheHanimSkeletonToo) {
  // Default pose of the 71-joint skeleton: every joint frame sits on its default centre, exactly.
  const Skeleton& s = hanimSkeleton();
  std::vector<Eigen::Isometry3d> world;
  evaluatePose(s, identityPose(s).rotations, Eigen::Vector3d::Zero(), world);
  ASSERT_EQ(world.size(), 71u);
  for (std::size_t j = 0; j < world.size(); ++j) {
    EXPECT_EQ(world[j].translation(), s.centres[j]) << s.names[j];
    EXPECT_TRUE(world[j].linear().isIdentity(0));
  }
  for (const auto& t : skinningTransforms(world, s.centres))
    EXPECT_TRUE(t.matrix().isIdentity(0));
}

TEST(Skinning, RotatingOneJointMovesOnlyItsWeightedVertices) {
  const JointCylinder c = makeCylinder(0.05, 0.6, 0.05);
  const auto world =
      poseOf(c.skeleton, {Eigen::Quaterniond::Identity(),
                          Eigen::Quaterniond(Eigen::AngleAxisd(40 * kDeg, Eigen::Vector3d::UnitX()))});
  for (SkinningMethod method : {SkinningMethod::kLinear, SkinningMethod::kDualQuaternion}) {
    SkinnedVertices out;
    ASSERT_TRUE(skin(bindingOf(c), world, method, out));
    std::size_t moved = 0, still = 0;
    for (std::size_t i = 0; i < out.positions.size(); ++i) {
      const float w = c.influences[i].weights[1];
      const double d = (out.positions[i] - c.mesh.positions[i]).norm();
      if (w == 0) {
        EXPECT_EQ(d, 0.0) << "vertex " << i << " has no weight on the rotated joint";
        ++still;
      } else if (w == 1) {
        // Fully bound: a rigid rotation about the joint centre.
        const Eigen::Vector3d expected =
            c.skeleton.centres[1] + Eigen::AngleAxisd(40 * kDeg, Eigen::Vector3d::UnitX()) *
                                        (c.mesh.positions[i] - c.skeleton.centres[1]);
        EXPECT_LT((out.positions[i] - expected).norm(), 1e-12);
        const Eigen::Vector3f n =
            (Eigen::AngleAxisf(40 * kDeg, Eigen::Vector3f::UnitX()) * c.mesh.normals[i]);
        EXPECT_LT((out.normals[i] - n).norm(), 1e-5f);
        ++moved;
      } else if (w > 0.05) {
        // Everything weighted moves, except points on the rotation axis itself.
        const Eigen::Vector3d rel = c.mesh.positions[i] - c.skeleton.centres[1];
        if (Eigen::Vector2d(rel.y(), rel.z()).norm() > 1e-9) {
          EXPECT_GT(d, 0.0) << "vertex " << i;
        }
      }
    }
    EXPECT_GT(moved, 100u);
    EXPECT_GT(still, 100u);
  }
}

// The LOA-1 bend requirement on a limb-like cylinder (radius 5 cm, weights blending over 1.5 radii either
// side of the joint). "Local volume" is the joint region: the blend zone plus one radius on each side. LBS
// loses about 13% of the blend zone itself at 90 degrees whatever the blend width (mid-blend sections shrink
// towards cos 45), which is about 8% of the joint region; DQS keeps the volume.
TEST(Skinning, BendingNinetyDegreesKeepsTrianglesAndVolume) {
  const double radius = 0.05, blend = 1.5 * radius;
  const JointCylinder c = makeCylinder(radius, 0.8, blend);
  for (const Eigen::Vector3d& axis : std::vector<Eigen::Vector3d>{
           Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitZ(), Eigen::Vector3d(1, 0, 1).normalized()}) {
    const auto world = poseOf(
        c.skeleton, {Eigen::Quaterniond::Identity(), Eigen::Quaterniond(Eigen::AngleAxisd(90 * kDeg, axis))});
    for (SkinningMethod method : {SkinningMethod::kLinear, SkinningMethod::kDualQuaternion}) {
      SCOPED_TRACE(std::string(method == SkinningMethod::kLinear ? "LBS" : "DQS") + " about " +
                   std::to_string(axis.x()) + " " + std::to_string(axis.z()));
      SkinnedVertices out;
      ASSERT_TRUE(skin(bindingOf(c), world, method, out));
      EXPECT_EQ(flippedTriangles(c, world, out), 0u);
      const double loss = localVolumeLoss(c, out, blend + radius);
      EXPECT_LE(loss, 0.10);
      EXPECT_GE(loss, -0.10);  // no large bulge either
      if (method == SkinningMethod::kDualQuaternion) {
        EXPECT_LE(std::abs(localVolumeLoss(c, out, blend)), 0.02);
      }
    }
  }
}

// The fold detector of the test above sees a fold: a blend only half a radius wide folds the inside of the
// bend.
TEST(Skinning, TooNarrowABlendFoldsAndIsDetected) {
  const JointCylinder c = makeCylinder(0.05, 0.8, 0.025);
  const auto world =
      poseOf(c.skeleton, {Eigen::Quaterniond::Identity(),
                          Eigen::Quaterniond(Eigen::AngleAxisd(90 * kDeg, Eigen::Vector3d::UnitX()))});
  SkinnedVertices out;
  ASSERT_TRUE(skinLbs(bindingOf(c), world, out));
  EXPECT_GT(flippedTriangles(c, world, out), 10u);
}

TEST(Skinning, DualQuaternionKeepsTheRadiusUnderTwistWhereLinearCollapses) {
  const JointCylinder c = makeCylinder(0.05, 0.6, 0.08);
  const auto world =
      poseOf(c.skeleton, {Eigen::Quaterniond::Identity(),
                          Eigen::Quaterniond(Eigen::AngleAxisd(150 * kDeg, Eigen::Vector3d::UnitY()))});
  double error[2] = {0, 0};
  int count = 0;
  for (SkinningMethod method : {SkinningMethod::kLinear, SkinningMethod::kDualQuaternion}) {
    SkinnedVertices out;
    ASSERT_TRUE(skin(bindingOf(c), world, method, out));
    double sum = 0;
    int n = 0;
    for (std::size_t i = 0; i < c.mesh.positions.size(); ++i) {
      if (std::abs(c.mesh.positions[i].y() - c.jointY) > c.blendHalfWidth) continue;
      const double radius = Eigen::Vector2d(out.positions[i].x(), out.positions[i].z()).norm();
      sum += std::abs(radius - c.radius) / c.radius;
      ++n;
    }
    error[method == SkinningMethod::kLinear ? 0 : 1] = sum / n;
    count = n;
  }
  EXPECT_GT(count, 100);
  // LBS pinches the twisted zone (the candy-wrapper effect); DQS rotates it and keeps the radius.
  EXPECT_GT(error[0], 0.15);
  EXPECT_LT(error[1], 0.01);
  EXPECT_LT(error[1], error[0] / 10);
}

TEST(Skinning, DualQuaternionBlendsTheShortWayRound) {
  // q and -q are the same rotation: a joint given as -q must skin like q.
  const JointCylinder c = makeCylinder(0.05, 0.6, 0.05);
  auto world =
      poseOf(c.skeleton, {Eigen::Quaterniond::Identity(),
                          Eigen::Quaterniond(Eigen::AngleAxisd(60 * kDeg, Eigen::Vector3d::UnitX()))});
  SkinnedVertices a, b;
  ASSERT_TRUE(skinDqs(bindingOf(c), world, a));
  // 360 + 60 degrees: the same matrix, the quaternion of the opposite sign.
  world = poseOf(c.skeleton, {Eigen::Quaterniond::Identity(),
                              Eigen::Quaterniond(Eigen::AngleAxisd(420 * kDeg, Eigen::Vector3d::UnitX()))});
  ASSERT_TRUE(skinDqs(bindingOf(c), world, b));
  for (std::size_t i = 0; i < a.positions.size(); ++i)
    ASSERT_LT((a.positions[i] - b.positions[i]).norm(), 1e-9);
}

TEST(Skinning, ErrorsNameTheVertex) {
  JointCylinder c = makeCylinder(0.05, 0.6, 0.05, 8, 5);
  const auto world = poseOf(c.skeleton, {Eigen::Quaterniond::Identity(), Eigen::Quaterniond::Identity()});
  SkinnedVertices out;
  c.influences[7].joints[1] = 9;
  c.influences[7].weights[1] = 0.5f;
  auto s = skinLbs(bindingOf(c), world, out);
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message().find("vertex 7 refers to a joint beyond the 2"), std::string::npos)
      << s.error().message();
  c = makeCylinder(0.05, 0.6, 0.05, 8, 5);
  c.influences[3].weights = {0, 0, 0, 0};
  s = skinDqs(bindingOf(c), world, out);
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message().find("vertex 3 has no positive finite weight"), std::string::npos)
      << s.error().message();
  c = makeCylinder(0.05, 0.6, 0.05, 8, 5);
  c.influences.pop_back();
  s = skinLbs(bindingOf(c), world, out);
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message().find("influence records"), std::string::npos);
}

TEST(Skinning, WeightsAreNormalised) {
  JointCylinder c = makeCylinder(0.05, 0.6, 0.05, 8, 5);
  for (SkinInfluence& inf : c.influences) {
    for (float& w : inf.weights)
      w *= 3;
  }
  const JointCylinder ref = makeCylinder(0.05, 0.6, 0.05, 8, 5);
  const auto world =
      poseOf(c.skeleton, {Eigen::Quaterniond::Identity(),
                          Eigen::Quaterniond(Eigen::AngleAxisd(30 * kDeg, Eigen::Vector3d::UnitZ()))});
  SkinnedVertices a, b;
  ASSERT_TRUE(skinLbs(bindingOf(c), world, a));
  ASSERT_TRUE(skinLbs(bindingOf(ref), world, b));
  for (std::size_t i = 0; i < a.positions.size(); ++i)
    EXPECT_LT((a.positions[i] - b.positions[i]).norm(), 1e-7);
}

}  // namespace
}  // namespace station::animation
