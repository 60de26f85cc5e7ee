// The photo bench's joint figure with the skeletons' conventions removed (joint_bias.h): a per-joint offset
// common to every body is taken out, estimated on the other bodies only.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "tests/fitting/photo/joint_bias.h"

namespace station::photo {
namespace {

TEST(PhotoBenchJoints, TheOtherBodiesMeanOffsetIsRemoved) {
  // Every body's vl5 sits 84 mm in front of the truth's (a convention), the elbows differ per body.
  const Vec3 convention(0, 0, 0.084);
  const std::map<std::string, Vec3> a = {{"vl5", convention + Vec3(0.002, 0, 0)},
                                         {"l_elbow", Vec3(0.03, 0, 0)}};
  const std::map<std::string, Vec3> b = {{"vl5", convention - Vec3(0.002, 0, 0)},
                                         {"l_elbow", Vec3(-0.01, 0, 0)}};
  const std::map<std::string, Vec3> c = {
      {"vl5", convention}, {"l_elbow", Vec3(0, 0.02, 0)}, {"skullbase", Vec3(0, 0, 0.04)}};
  const testing::BiasRemoved r = testing::biasRemoved(c, {&a, &b});
  // vl5: the others' mean is the convention, nothing is left.
  ASSERT_TRUE(r.perJoint.count("vl5"));
  EXPECT_NEAR(r.perJoint.at("vl5"), 0.0, 1e-12);
  // l_elbow: (0, 0.02, 0) - (0.01, 0, 0).
  EXPECT_NEAR(r.perJoint.at("l_elbow"), std::hypot(0.01, 0.02), 1e-12);
  // skullbase: no other body has it, so there is no offset to remove and it is left out.
  EXPECT_FALSE(r.perJoint.count("skullbase"));
  EXPECT_NEAR(r.mean, 0.5 * std::hypot(0.01, 0.02), 1e-12);
  const testing::BiasRemoved none = testing::biasRemoved(a, {});
  EXPECT_TRUE(none.perJoint.empty());
  EXPECT_EQ(none.mean, 0.0);
}

}  // namespace
}  // namespace station::photo
