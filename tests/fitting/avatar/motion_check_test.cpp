// motionFolds: the generic body played as an avatar folds nothing of its own; a creased avatar folds in every
// frame, by segment (in the worst frame and over the clip); bad input is refused.

#include <gtest/gtest.h>

#include "fitting/animation/default_motion.h"
#include "fitting/avatar/motion_check.h"
#include "fitting/hanim/hanim.h"

namespace station::avatar {
namespace {

// A knee bend from straight to 90 degrees in `frames` frames.
animation::Motion kneeBend(std::size_t frames) {
  const animation::Skeleton skeleton = animation::hanimSkeleton();
  animation::Motion m = animation::identityMotion(skeleton, frames, 30, "knee bend");
  const std::size_t knee = static_cast<std::size_t>(*hanim::jointIndex("l_knee"));
  for (std::size_t f = 0; f < frames; ++f)
    m.rotations[f * m.joints.size() + knee] = Eigen::Quaterniond(
        Eigen::AngleAxisd(1.5708 * static_cast<double>(f) / static_cast<double>(frames - 1), Vec3::UnitX()));
  return m;
}

TEST(MotionFolds, TheGenericBodyAsAnAvatarFoldsNothingOfItsOwn) {
  const body::GenericBody& g = body::buildGenericBody();
  const FittedBody fitted = genericFitted(g);
  auto walk = animation::defaultMotion();
  ASSERT_TRUE(walk) << walk.error().toString();
  auto folds = motionFolds(g, fitted, *walk);
  ASSERT_TRUE(folds) << folds.error().toString();
  EXPECT_EQ(folds->framesChecked, walk->frameCount);
  EXPECT_EQ(folds->totalFolded, 0u);
  EXPECT_EQ(folds->framesWithFolds, 0u);
  EXPECT_TRUE(folds->worstTriangles.empty());
  EXPECT_TRUE(folds->totalBySegment.empty());
  auto every3 = motionFolds(g, fitted, *walk, 3);
  ASSERT_TRUE(every3);
  EXPECT_EQ(every3->framesChecked, (walk->frameCount + 2) / 3);
}

TEST(MotionFolds, AnAvatarWithATurnedTriangleFoldsInEveryFrameWhereItIs) {
  const body::GenericBody& g = body::buildGenericBody();
  FittedBody fitted = genericFitted(g);
  // Turn one calf triangle over: its first corner mirrored through the opposite edge.
  const int calf = *hanim::jointIndex("l_knee");
  std::size_t tri = 0;
  while (g.triangleSegment[tri] != calf)
    ++tri;
  const Tri& t = g.skin.triangles[tri];
  const Vec3 mid = 0.5 * (fitted.restPositions[t[1]] + fitted.restPositions[t[2]]);
  fitted.restPositions[t[0]] = mid + 0.8 * (mid - fitted.restPositions[t[0]]);
  auto folds = motionFolds(g, fitted, kneeBend(10));
  ASSERT_TRUE(folds) << folds.error().toString();
  EXPECT_EQ(folds->framesChecked, 10u);
  EXPECT_EQ(folds->framesWithFolds, 10u) << "the triangle faces inwards in every pose";
  EXPECT_GE(folds->worstFolded, 1u);
  EXPECT_GE(folds->totalFolded, 10u);
  ASSERT_FALSE(folds->worstTriangles.empty());
  EXPECT_NE(std::find(folds->worstTriangles.begin(), folds->worstTriangles.end(), tri),
            folds->worstTriangles.end());
  EXPECT_EQ(folds->worstBySegment.count("l_calf"), 1u) << "named by the segment it belongs to";
  // Over the clip: every folded triangle-frame counted once, under its segment.
  std::size_t sum = 0;
  for (const auto& [segment, n] : folds->totalBySegment)
    sum += n;
  EXPECT_EQ(sum, folds->totalFolded);
  ASSERT_EQ(folds->totalBySegment.count("l_calf"), 1u);
  EXPECT_GE(folds->totalBySegment.at("l_calf"), 10u) << "the turned calf triangle folds in all 10 frames";
}

TEST(MotionFolds, BadInputIsRefusedWithTheReason) {
  const body::GenericBody& g = body::buildGenericBody();
  const FittedBody fitted = genericFitted(g);
  auto zeroStep = motionFolds(g, fitted, kneeBend(4), 0);
  ASSERT_FALSE(zeroStep);
  EXPECT_NE(zeroStep.error().message().find("step"), std::string::npos);
  animation::Motion broken = kneeBend(4);
  broken.rotations.pop_back();
  EXPECT_FALSE(motionFolds(g, fitted, broken));
  FittedBody shortBody = fitted;
  shortBody.restPositions.pop_back();
  EXPECT_FALSE(motionFolds(g, shortBody, kneeBend(4)));
}

}  // namespace
}  // namespace station::avatar
