// BVH reader: hierarchy, channel orders, forward kinematics against hand computation, errors, shared files.

#include "fitting/animation/bvh.h"

#include <gtest/gtest.h>

#include <string>

#include "tests/support/test_data.h"

namespace station::animation {
namespace {

// A root with 6 channels in the given rotation order, one child with 3 rotation channels and an end site.
std::string twoJointBvh(const std::string& rootRotOrder, const std::string& childRotOrder,
                        const std::string& frameLines, int frames) {
  return "HIERARCHY\n"
         "ROOT Hips\n"
         "{\n"
         "  OFFSET 0 0 0\n"
         "  CHANNELS 6 Xposition Yposition Zposition " +
         rootRotOrder +
         "\n"
         "  JOINT Chest\n"
         "  {\n"
         "    OFFSET 0 2 0\n"
         "    CHANNELS 3 " +
         childRotOrder +
         "\n"
         "    End Site\n"
         "    {\n"
         "      OFFSET 1 0 0\n"
         "    }\n"
         "  }\n"
         "}\n"
         "MOTION\n"
         "Frames: " +
         std::to_string(frames) +
         "\n"
         "Frame Time: 0.04\n" +
         frameLines;
}

Eigen::Vector3d endSite(const Bvh& bvh, std::size_t frame) {
  const auto g = bvhGlobalTransforms(bvh, frame);
  return g[1] * bvh.joints[1].endSites[0];
}

TEST(BvhReader, ParsesHierarchyChannelsAndFrames) {
  const auto bvh = readBvh(twoJointBvh("Zrotation Xrotation Yrotation", "Xrotation Yrotation Zrotation",
                                       "1 2 3 0 0 0 0 0 0\n4 5 6 10 20 30 40 50 60\n", 2),
                           "two.bvh");
  ASSERT_TRUE(bvh) << bvh.error().message();
  ASSERT_EQ(bvh->joints.size(), 2u);
  EXPECT_EQ(bvh->joints[0].name, "Hips");
  EXPECT_EQ(bvh->joints[1].name, "Chest");
  EXPECT_EQ(bvh->joints[1].parent, 0);
  EXPECT_EQ(bvh->channelCount, 9u);
  EXPECT_EQ(bvh->joints[1].firstChannel, 6u);
  EXPECT_EQ(bvh->frameCount, 2u);
  EXPECT_DOUBLE_EQ(bvh->fps(), 25.0);
  EXPECT_EQ(bvh->joints[0].channels[3], BvhChannel::kZrotation);
  EXPECT_EQ(bvh->joints[0].channels[4], BvhChannel::kXrotation);
  EXPECT_EQ(bvh->joints[0].channels[5], BvhChannel::kYrotation);
  ASSERT_EQ(bvh->joints[1].endSites.size(), 1u);
  EXPECT_TRUE(bvh->joints[1].endSites[0].isApprox(Eigen::Vector3d(1, 0, 0)));
  EXPECT_DOUBLE_EQ(bvh->frame(1)[8], 60.0);
  EXPECT_EQ(bvh->findJoint("Chest"), std::optional<std::size_t>(1));
  EXPECT_FALSE(bvh->findJoint("Head"));
}

TEST(BvhReader, RestPoseAndTranslationFollowOffsets) {
  const auto bvh = readBvh(
      twoJointBvh("Zrotation Yrotation Xrotation", "Zrotation Yrotation Xrotation", "1 2 3 0 0 0 0 0 0\n", 1),
      "t.bvh");
  ASSERT_TRUE(bvh) << bvh.error().message();
  const auto rest = bvhGlobalTransforms(*bvh, std::nullopt);
  EXPECT_TRUE(rest[1].translation().isApprox(Eigen::Vector3d(0, 2, 0)));
  // Frame 0: root translated by (1, 2, 3), no rotation: end site at (1,2,3) + (0,2,0) + (1,0,0).
  EXPECT_TRUE(endSite(*bvh, 0).isApprox(Eigen::Vector3d(2, 4, 3), 1e-12));
}

// Hand computation, column vectors: R = R_first * R_second * R_third in channel order.
// Rx(90) * Ry(90) * (1,0,0) = Rx(90) * (0,0,-1) = (0,1,0);  Ry(90) * Rx(90) * (1,0,0) = Ry(90) * (1,0,0) =
// (0,0,-1).
TEST(BvhReader, RotationOrderIsChannelOrder) {
  const auto xy = readBvh(twoJointBvh("Zrotation Yrotation Xrotation", "Xrotation Yrotation Zrotation",
                                      "0 0 0 0 0 0 90 90 0\n", 1),
                          "xy.bvh");
  const auto yx = readBvh(twoJointBvh("Zrotation Yrotation Xrotation", "Yrotation Xrotation Zrotation",
                                      "0 0 0 0 0 0 90 90 0\n", 1),
                          "yx.bvh");
  ASSERT_TRUE(xy) << xy.error().message();
  ASSERT_TRUE(yx) << yx.error().message();
  // End site = chest position (0,2,0) + R * (1,0,0).
  EXPECT_TRUE(endSite(*xy, 0).isApprox(Eigen::Vector3d(0, 3, 0), 1e-12)) << endSite(*xy, 0).transpose();
  EXPECT_TRUE(endSite(*yx, 0).isApprox(Eigen::Vector3d(0, 2, -1), 1e-12)) << endSite(*yx, 0).transpose();
}

// Root rotation Z=90 (channel order Z X Y with X=Y=0): the chest offset (0,2,0) turns to (-2,0,0) and the end
// site offset (1,0,0) to (0,1,0); then the chest's own Zrotation of -90 turns the end site back to (1,0,0).
TEST(BvhReader, RootRotationCarriesChildren) {
  const auto bvh = readBvh(twoJointBvh("Zrotation Xrotation Yrotation", "Zrotation Xrotation Yrotation",
                                       "0 0 0 90 0 0 0 0 0\n5 0 0 90 0 0 -90 0 0\n", 2),
                           "r.bvh");
  ASSERT_TRUE(bvh) << bvh.error().message();
  const auto g0 = bvhGlobalTransforms(*bvh, 0);
  EXPECT_TRUE(g0[1].translation().isApprox(Eigen::Vector3d(-2, 0, 0), 1e-12));
  EXPECT_TRUE(endSite(*bvh, 0).isApprox(Eigen::Vector3d(-2, 1, 0), 1e-12));
  EXPECT_TRUE(endSite(*bvh, 1).isApprox(Eigen::Vector3d(4, 0, 0), 1e-12)) << endSite(*bvh, 1).transpose();
}

// A chain of three rotations in each of the six orders against an explicit product.
TEST(BvhReader, AllSixRotationOrdersMatchExplicitProducts) {
  const char* axes[3] = {"X", "Y", "Z"};
  const int orders[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  const double angles[3] = {30, -50, 70};  // degrees for channel 1, 2, 3 in file order
  for (const auto& o : orders) {
    std::string order;
    for (int k = 0; k < 3; ++k)
      order += std::string(k ? " " : "") + axes[o[k]] + "rotation";
    const auto bvh =
        readBvh(twoJointBvh("Zrotation Yrotation Xrotation", order, "0 0 0 0 0 0 30 -50 70\n", 1), "o.bvh");
    ASSERT_TRUE(bvh) << bvh.error().message();
    Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
    for (int k = 0; k < 3; ++k) {
      r = r * Eigen::AngleAxisd(angles[k] * M_PI / 180, Eigen::Vector3d::Unit(o[k])).toRotationMatrix();
    }
    const Eigen::Vector3d expected = Eigen::Vector3d(0, 2, 0) + r * Eigen::Vector3d(1, 0, 0);
    EXPECT_TRUE(endSite(*bvh, 0).isApprox(expected, 1e-12)) << order;
  }
}

TEST(BvhReader, PositionChannelsOnAJointAddToTheOffset) {
  const std::string text =
      "HIERARCHY\nROOT root\n{\n OFFSET 0 0 0\n CHANNELS 3 Xrotation Yrotation Zrotation\n"
      " JOINT arm\n {\n  OFFSET 1 0 0\n  CHANNELS 6 Xposition Yposition Zposition Xrotation Yrotation "
      "Zrotation\n"
      "  End Site\n  {\n   OFFSET 0 1 0\n  }\n }\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n0 0 0 0.5 0 0 0 0 "
      "0\n";
  const auto bvh = readBvh(text, "p.bvh");
  ASSERT_TRUE(bvh) << bvh.error().message();
  EXPECT_EQ(bvh->joints[0].channels.size(), 3u);
  const auto g = bvhGlobalTransforms(*bvh, 0);
  EXPECT_TRUE(g[1].translation().isApprox(Eigen::Vector3d(1.5, 0, 0)));
}

TEST(BvhReader, AcceptsOddButLegalSpelling) {
  // Brace on the name line, names with spaces, '+' signs, ".5" numbers, CRLF line ends, blank lines.
  const std::string text =
      "HIERARCHY\r\nROOT my root {\r\n OFFSET +0 .5 -.5\r\n CHANNELS 3 Zrotation Xrotation Yrotation\r\n"
      " End Site\r\n {\r\n  OFFSET 0 1 0\r\n }\r\n}\r\nMOTION\r\nFrames:\t2\r\nFrame Time: .0083333\r\n"
      "1 2 3\r\n\r\n4 5 6\r\n\r\n";
  const auto bvh = readBvh(text, "odd.bvh");
  ASSERT_TRUE(bvh) << bvh.error().message();
  EXPECT_EQ(bvh->joints[0].name, "my root");
  EXPECT_DOUBLE_EQ(bvh->joints[0].offset.y(), 0.5);
  EXPECT_EQ(bvh->frameCount, 2u);
  EXPECT_NEAR(bvh->fps(), 120.0, 0.01);
  EXPECT_DOUBLE_EQ(bvh->frame(1)[2], 6.0);
}

// The first line of the message, and that it carries "name:line:".
void expectError(const std::string& text, const std::string& where, const std::string& what) {
  const auto bvh = readBvh(text, "bad.bvh");
  ASSERT_FALSE(bvh) << "expected an error containing '" << what << "'";
  EXPECT_EQ(bvh.error().code(), ErrorCode::kParse);
  EXPECT_NE(bvh.error().message().find(where), std::string::npos) << bvh.error().message();
  EXPECT_NE(bvh.error().message().find(what), std::string::npos) << bvh.error().message();
}

const std::string kGood = twoJointBvh("Zrotation Xrotation Yrotation", "Zrotation Xrotation Yrotation",
                                      "0 0 0 0 0 0 0 0 0\n1 1 1 1 1 1 1 1 1\n", 2);

TEST(BvhReaderErrors, MissingValuesNameTheLine) {
  // Lines 19 and 20 are the frame lines of the two-joint file.
  expectError(twoJointBvh("Zrotation Xrotation Yrotation", "Zrotation Xrotation Yrotation",
                          "0 0 0 0 0 0 0 0 0\n1 1 1 1 1 1 1 1\n", 2),
              "bad.bvh:20:", "8 values, 9 expected");
}

TEST(BvhReaderErrors, ExtraValuesNameTheLine) {
  expectError(twoJointBvh("Zrotation Xrotation Yrotation", "Zrotation Xrotation Yrotation",
                          "0 0 0 0 0 0 0 0 0 7\n1 1 1 1 1 1 1 1 1\n", 2),
              "bad.bvh:19:", "extra values");
}

TEST(BvhReaderErrors, NanAndInfAreRejected) {
  expectError(twoJointBvh("Zrotation Xrotation Yrotation", "Zrotation Xrotation Yrotation",
                          "0 0 0 0 0 0 0 0 0\n1 1 1 1 nan 1 1 1 1\n", 2),
              "bad.bvh:20:", "Hips.Xrotation) is NaN or infinite");
  expectError(twoJointBvh("Zrotation Xrotation Yrotation", "Zrotation Xrotation Yrotation",
                          "0 0 0 0 0 0 0 0 inf\n1 1 1 1 1 1 1 1 1\n", 2),
              "bad.bvh:19:", "NaN or infinite");
  expectError("HIERARCHY\nROOT a\n{\n OFFSET 0 nan 0\n CHANNELS 0\n}\nMOTION\nFrames: 0\nFrame Time: 1\n",
              "bad.bvh:4:", "NaN or infinite");
}

TEST(BvhReaderErrors, FrameCountMustMatchTheData) {
  const std::string longLine = "10.25 10.25 10.25 10.25 10.25 10.25 10.25 10.25 10.25\n";
  expectError(
      twoJointBvh("Zrotation Xrotation Yrotation", "Zrotation Xrotation Yrotation", longLine + longLine, 3),
      "bad.bvh:", "only 2 frame lines");
  expectError(twoJointBvh("Zrotation Xrotation Yrotation", "Zrotation Xrotation Yrotation",
                          "0 0 0 0 0 0 0 0 0\n1 1 1 1 1 1 1 1 1\n", 1),
              "bad.bvh:20:", "more frame lines than");
}

TEST(BvhReaderErrors, AbsurdFrameCountIsRejectedBeforeAllocating) {
  expectError(twoJointBvh("Zrotation Xrotation Yrotation", "Zrotation Xrotation Yrotation",
                          "0 0 0 0 0 0 0 0 0\n", 9000000),
              "bad.bvh:17:", "the frame count is wrong or the file is truncated");
  // A count the text could hold passes this guard and fails later on the missing lines.
  expectError(twoJointBvh("Zrotation Xrotation Yrotation", "Zrotation Xrotation Yrotation",
                          "10.25 10.25 10.25 10.25 10.25 10.25 10.25 10.25 10.25\n", 2),
              "bad.bvh:", "only 1 frame lines");
  // Zero frames is legal.
  const auto empty = readBvh(
      twoJointBvh("Zrotation Xrotation Yrotation", "Zrotation Xrotation Yrotation", "", 0), "empty.bvh");
  ASSERT_TRUE(empty) << empty.error().message();
  EXPECT_EQ(empty->frameCount, 0u);
}

TEST(BvhReaderErrors, UnbalancedBraces) {
  // Missing '}' for the root: MOTION appears inside it.
  expectError(
      "HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS 1 Xrotation\n JOINT b\n {\n  OFFSET 0 1 0\n"
      "  CHANNELS 1 Xrotation\n }\nMOTION\nFrames: 0\nFrame Time: 1\n",
      "bad.bvh:11:", "unbalanced braces");
  // One '}' too many.
  expectError(
      "HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS 1 Xrotation\n}\n}\nMOTION\nFrames: 0\nFrame Time: 1\n",
      "bad.bvh:7:", "unbalanced braces");
  // The file ends inside a joint.
  expectError("HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS 1 Xrotation\n",
              "bad.bvh:", "ends inside joint a");
}

TEST(BvhReaderErrors, BadHierarchy) {
  expectError(
      "HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS 1 Xrotation\n JOINT a\n {\n  OFFSET 0 1 0\n"
      "  CHANNELS 1 Xrotation\n }\n}\nMOTION\nFrames: 0\nFrame Time: 1\n",
      "bad.bvh:6:", "duplicate joint name 'a'");
  expectError(
      "HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n JOINT b\n {\n  OFFSET 0 1 0\n  CHANNELS 1 Xrotation\n }\n}\n"
      "MOTION\nFrames: 0\nFrame Time: 1\n",
      "bad.bvh:5:", "no CHANNELS");
  expectError(
      "HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS 1 Xrotation\n JOINT b\n {\n  OFFSET 0 1 0\n }\n}\n"
      "MOTION\nFrames: 0\nFrame Time: 1\n",
      "bad.bvh:9:", "joint b has no CHANNELS");
  expectError(
      "HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS 2 Xrotation Wrotation\n}\nMOTION\nFrames: 0\nFrame "
      "Time: 1\n",
      "bad.bvh:5:", "unknown channel 'Wrotation'");
  expectError(
      "HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS 2 Xrotation Xrotation\n}\nMOTION\nFrames: 0\nFrame "
      "Time: 1\n",
      "bad.bvh:5:", "repeated");
  expectError("HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS 7 Xrotation\n}\n", "bad.bvh:5:", "at most 6");
  expectError("HIERARCHY\nROOT a\n{\n OFFSET 0 0\n CHANNELS 1 Xrotation\n}\n",
              "bad.bvh:5:", "needs 3 numbers");
  expectError(
      "HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS 1 Xrotation\n End Site\n {\n  OFFSET 0 1 0\n"
      "  CHANNELS 1 Xrotation\n }\n}\n",
      "bad.bvh:9:", "End Site of a may hold only an OFFSET");
  expectError("ROOT a\n", "bad.bvh:1:", "expected HIERARCHY");
  expectError(
      "HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS 1 Xrotation\n}\nMOTION\nFrames: 1\nFrame Time: 0\n0\n",
      "bad.bvh:9:", "positive number of seconds");
  expectError(
      "HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS 1 Xrotation\n}\nMOTION\nFrames: -3\nFrame Time: 1\n",
      "bad.bvh:8:", "non-negative whole number");
  expectError(
      "HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS 1 Xrotation\n}\nMOTION\nFrames: 1\nFrame Time: "
      "1\nabc\n",
      "bad.bvh:10:", "'abc') is not a number");
}

TEST(BvhReaderErrors, LimitsBoundJointsAndFrames) {
  BvhLimits limits;
  limits.maxFrames = 1;
  const auto bvh = readBvh(kGood, "lim.bvh", limits);
  ASSERT_FALSE(bvh);
  EXPECT_NE(bvh.error().message().find("more than the limit"), std::string::npos) << bvh.error().message();
  limits = {};
  limits.maxJoints = 1;
  const auto bvh2 = readBvh(kGood, "lim.bvh", limits);
  ASSERT_FALSE(bvh2);
  EXPECT_NE(bvh2.error().message().find("more than 1 joints"), std::string::npos) << bvh2.error().message();
}

TEST(BvhReader, ReadsThousandsOfFrames) {
  std::string lines;
  const int frames = 6000;
  for (int f = 0; f < frames; ++f) {
    lines += std::to_string(f * 0.01) + " 0 0 " + std::to_string(f % 360) + " 0 0 1.5 -2.25 3\n";
  }
  const auto bvh =
      readBvh(twoJointBvh("Zrotation Xrotation Yrotation", "Zrotation Xrotation Yrotation", lines, frames),
              "long.bvh");
  ASSERT_TRUE(bvh) << bvh.error().message();
  EXPECT_EQ(bvh->frameCount, 6000u);
  EXPECT_DOUBLE_EQ(bvh->frame(5999)[3], 5999 % 360);
  EXPECT_NEAR(bvh->frame(4000)[0], 40.0, 1e-9);
}

TEST(BvhReader, MissingFileIsNotFound) {
  const auto bvh = loadBvh("/nonexistent/walk.bvh");
  ASSERT_FALSE(bvh);
  EXPECT_EQ(bvh.error().code(), ErrorCode::kNotFound);
}

std::size_t endSiteCount(const Bvh& bvh) {
  std::size_t n = 0;
  for (const BvhJoint& j : bvh.joints)
    n += j.endSites.size();
  return n;
}

struct SharedFile {
  const char* path;
  std::size_t joints, endSites, channels, frames;
  double fps;
  const char* root;
};

class SharedBvh : public ::testing::TestWithParam<SharedFile> {};

TEST_P(SharedBvh, LoadsWithExpectedCounts) {
  const SharedFile& f = GetParam();
  STATION_REQUIRE_SHARED(path, f.path);
  const auto bvh = loadBvh(path);
  ASSERT_TRUE(bvh) << bvh.error().message();
  EXPECT_EQ(bvh->joints.size(), f.joints);
  EXPECT_EQ(endSiteCount(*bvh), f.endSites);
  EXPECT_EQ(bvh->channelCount, f.channels);
  EXPECT_EQ(bvh->frameCount, f.frames);
  EXPECT_NEAR(bvh->fps(), f.fps, 0.05);
  EXPECT_EQ(bvh->joints[0].name, f.root);
  EXPECT_EQ(bvh->values.size(), f.frames * f.channels);
}

// Counts from the data's SOURCE.txt (an independent Python census of the same files).
INSTANTIATE_TEST_SUITE_P(
    Files, SharedBvh,
    ::testing::Values(
        SharedFile{"motion/cmu/cmu_12_01_walk.bvh", 31, 7, 96, 524, 120.0, "Hips"},
        SharedFile{"motion/cmu/cmu_60_12_salsa_lead_scaled.bvh", 43, 14, 132, 1690, 120.0, "hip"},
        SharedFile{"motion/cmu/cmu_61_12_salsa_follow_scaled.bvh", 43, 14, 132, 1690, 120.0, "hip"},
        SharedFile{"motion/makehuman/walk1.bvh", 75, 16, 228, 14, 24.0, "Root"},
        SharedFile{"motion/makehuman/zombieWalk1.bvh", 75, 16, 228, 31, 24.0, "Root"},
        SharedFile{"motion/makehuman/dance1.bvh", 75, 16, 228, 1, 24.0, "Root"},
        SharedFile{"motion/makehuman/tpose.bvh", 173, 49, 951, 1, 24.0, "root"},
        SharedFile{"motion/makehuman/benchmark.bvh", 163, 49, 891, 1, 24.0, "root"}));

}  // namespace
}  // namespace station::animation
