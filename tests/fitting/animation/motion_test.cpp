// Pose evaluation, motion sampling and resampling, and the built-in default motion.

#include "fitting/animation/motion.h"

#include <gtest/gtest.h>

#include <cmath>

#include "fitting/animation/default_motion.h"
#include "fitting/animation/skeleton.h"

namespace station::animation {
namespace {

constexpr double kDeg = M_PI / 180.0;

Eigen::Quaterniond about(const Eigen::Vector3d& axis, double degrees) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(degrees * kDeg, axis));
}

Skeleton chain() {
  Skeleton s;
  s.names = {"root", "mid", "tip"};
  s.parents = {-1, 0, 1};
  s.centres = {Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(0, 0.5, 0), Eigen::Vector3d(0.5, 0.5, 0)};
  return s;
}

TEST(PoseEvaluator, ComposesRotationsAboutCentresDownTheHierarchy) {
  const Skeleton s = chain();
  ASSERT_TRUE(s.check());
  Pose p = identityPose(s);
  // Root turns 90 about Z: mid (0.5 below the root) swings to +X. Mid turns 90 about X: the tip's offset
  // (0.5, 0, 0) lies on that axis, so mid's rotation leaves it and the root's turns it to +Y. Then everything
  // shifts by +1 in X.
  p.rotations[0] = about(Eigen::Vector3d::UnitZ(), 90);
  p.rotations[1] = about(Eigen::Vector3d::UnitX(), 90);
  p.rootTranslation = Eigen::Vector3d(1, 0, 0);
  const auto world = evaluatePose(s, p);
  ASSERT_TRUE(world);
  const auto pos = jointPositions(*world);
  EXPECT_TRUE(pos[0].isApprox(Eigen::Vector3d(1, 1, 0), 1e-12));
  EXPECT_TRUE(pos[1].isApprox(Eigen::Vector3d(1.5, 1, 0), 1e-12)) << pos[1].transpose();
  EXPECT_TRUE(pos[2].isApprox(Eigen::Vector3d(1.5, 1.5, 0), 1e-12)) << pos[2].transpose();
  const Eigen::Matrix3d expected =
      (about(Eigen::Vector3d::UnitZ(), 90) * about(Eigen::Vector3d::UnitX(), 90)).toRotationMatrix();
  EXPECT_TRUE((*world)[2].linear().isApprox(expected, 1e-12));
}

TEST(PoseEvaluator, RejectsMismatchedPoses) {
  Pose p;
  p.rotations.resize(2);
  EXPECT_FALSE(evaluatePose(chain(), p));
  Skeleton bad = chain();
  bad.parents[1] = 2;
  EXPECT_FALSE(bad.check());
}

TEST(PoseEvaluator, HanimSkeletonIsTheLoa2Table) {
  const Skeleton& s = hanimSkeleton();
  ASSERT_TRUE(s.check());
  EXPECT_EQ(s.size(), 71u);
  EXPECT_EQ(s.names[0], "HumanoidRoot");
  ASSERT_TRUE(s.find("l_elbow"));
  EXPECT_EQ(s.names[static_cast<std::size_t>(s.parents[*s.find("l_elbow")])], "l_shoulder");
  EXPECT_GT(s.centres[*s.find("l_hip")].x(), 0.0);  // the left is +X
}

Motion spinning(double fps, std::size_t frames, double degreesPerSecond) {
  Motion m = identityMotion(chain(), frames, fps, "spin");
  for (std::size_t f = 0; f < frames; ++f) {
    m.rotations[f * 3 + 1] = about(Eigen::Vector3d::UnitX(), degreesPerSecond * static_cast<double>(f) / fps);
    m.rootTranslation[f] = Eigen::Vector3d(0.5 * static_cast<double>(f) / fps, 0, 0);
  }
  return m;
}

TEST(Motion, SamplePoseInterpolatesBetweenFrames) {
  const Motion m = spinning(10, 11, 90);
  ASSERT_TRUE(m.check());
  const Pose p = samplePose(m, 0.25);  // between frames 2 and 3: 22.5 degrees
  EXPECT_NEAR(p.rotations[1].angularDistance(about(Eigen::Vector3d::UnitX(), 22.5)), 0.0, 1e-9);
  EXPECT_NEAR(p.rootTranslation.x(), 0.125, 1e-12);
  const Pose late = samplePose(m, 99);  // clamped to the last frame
  EXPECT_NEAR(late.rotations[1].angularDistance(about(Eigen::Vector3d::UnitX(), 90)), 0.0, 1e-9);
}

TEST(Motion, ResamplingKeepsDurationAndMotion) {
  const Motion m = spinning(120, 121, 90);  // 1 s
  for (double fps : {30.0, 24.0, 60.0, 200.0}) {
    const auto r = resample(m, fps);
    ASSERT_TRUE(r) << r.error().message();
    EXPECT_EQ(r->frameCount, static_cast<std::size_t>(std::llround(fps)) + 1);
    EXPECT_NEAR(r->durationSeconds(), m.durationSeconds(), 1e-12);
    for (std::size_t k = 0; k < r->frameCount; ++k) {
      const double t = static_cast<double>(k) / fps;
      EXPECT_NEAR(r->frame(k)[1].angularDistance(about(Eigen::Vector3d::UnitX(), 90 * t)), 0.0, 1e-9)
          << fps << " " << k;
      EXPECT_NEAR(r->rootTranslation[k].x(), 0.5 * t, 1e-12);
    }
    ASSERT_TRUE(r->check());
  }
  // A duration that is not a whole number of output frames: within half an output frame.
  const Motion odd = spinning(120, 131, 90);  // 1.0833 s
  const auto r = resample(odd, 30);
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->durationSeconds(), odd.durationSeconds(), 0.5 / 30 + 1e-9);
  EXPECT_NEAR(r->frame(r->frameCount - 1)[1].angularDistance(odd.frame(130)[1]), 0.0, 1e-12);
}

TEST(Motion, ResamplingRejectsBadRates) {
  const Motion m = spinning(120, 5, 90);
  EXPECT_FALSE(resample(m, 0));
  EXPECT_FALSE(resample(m, -30));
  EXPECT_FALSE(resample(m, 5000));
  EXPECT_FALSE(resample(m, std::nan("")));
}

TEST(Motion, CheckFindsBrokenMotions) {
  Motion m = spinning(30, 4, 90);
  m.rotations[5] = Eigen::Quaterniond(2, 0, 0, 0);
  const Status s = m.check();
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message().find("frame 1, joint tip is not a unit quaternion"), std::string::npos)
      << s.error().message();
  m = spinning(30, 4, 90);
  m.rootTranslation.pop_back();
  EXPECT_FALSE(m.check());
}

TEST(Motion, PoseForSkeletonMatchesByName) {
  Motion m = identityMotion(chain(), 1, 30, "m");
  std::swap(m.joints[0], m.joints[2]);  // "tip", "mid", "root"
  Pose p = identityPose(chain());
  p.rotations[0] = about(Eigen::Vector3d::UnitY(), 10);  // the motion's "tip"
  const Pose q = poseForSkeleton(m, p, chain());
  EXPECT_NEAR(q.rotations[2].angularDistance(about(Eigen::Vector3d::UnitY(), 10)), 0.0, 1e-12);
  EXPECT_NEAR(q.rotations[0].angularDistance(Eigen::Quaterniond::Identity()), 0.0, 1e-12);
}

std::vector<Eigen::Vector3d> posed(const Motion& m, std::size_t f) {
  std::vector<Eigen::Isometry3d> world;
  evaluatePose(hanimSkeleton(), m.frame(f), m.rootTranslation[f], world);
  return jointPositions(world);
}

TEST(DefaultMotion, IsAValidSeamlessLoopThatSteps) {
  const auto m = defaultMotion();
  ASSERT_TRUE(m) << m.error().message();
  ASSERT_TRUE(m->check()) << m->check().error().message();
  EXPECT_EQ(m->joints, hanimSkeleton().names);
  EXPECT_NEAR(m->durationSeconds(), 2.4, 1e-12);
  for (std::size_t j = 0; j < m->joints.size(); ++j) {
    EXPECT_NEAR(m->frame(0)[j].angularDistance(m->frame(m->frameCount - 1)[j]), 0.0, 1e-9) << m->joints[j];
  }
  const Skeleton& s = hanimSkeleton();
  const std::size_t lKnee = *s.find("l_knee"), rKnee = *s.find("r_knee"), lAnkle = *s.find("l_ankle");
  const std::size_t rAnkle = *s.find("r_ankle"), lWrist = *s.find("l_wrist");
  double lLift = 0, rLift = 0, wristSwing = 0, lowestAnkle = 10;
  std::size_t lTop = 0, rTop = 0;
  for (std::size_t f = 0; f < m->frameCount; ++f) {
    const auto p = posed(*m, f);
    const double l = p[lKnee].y() - s.centres[lKnee].y(), r = p[rKnee].y() - s.centres[rKnee].y();
    if (l > lLift) lLift = l, lTop = f;
    if (r > rLift) rLift = r, rTop = f;
    wristSwing = std::max(wristSwing, std::abs(p[lWrist].z() - s.centres[lWrist].z()));
    lowestAnkle =
        std::min({lowestAnkle, p[lAnkle].y() - s.centres[lAnkle].y(), p[rAnkle].y() - s.centres[rAnkle].y()});
  }
  EXPECT_GT(lLift, 0.1);
  EXPECT_GT(rLift, 0.1);
  // Half a step cycle apart (0.6 s at 30 fps = 18 frames).
  EXPECT_NEAR(std::abs(static_cast<double>(lTop) - static_cast<double>(rTop)), 18.0, 2.0);
  EXPECT_GT(wristSwing, 0.05);
  // The standing foot never sinks into the floor.
  EXPECT_GT(lowestAnkle, -1e-9);
}

TEST(DefaultMotion, RejectsBadOptions) {
  DefaultMotionOptions o;
  o.fps = 0;
  EXPECT_FALSE(defaultMotion(o));
  o = {};
  o.cycles = 0;
  EXPECT_FALSE(defaultMotion(o));
  o = {};
  o.hipFlexDegrees = 120;
  EXPECT_FALSE(defaultMotion(o));
}

}  // namespace
}  // namespace station::animation
