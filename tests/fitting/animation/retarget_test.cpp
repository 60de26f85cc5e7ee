// Retargeting BVH clips to H-Anim joints: map choice, unknown joints, axes, rest-pose alignment, root motion.

#include "fitting/animation/retarget.h"

#include <gtest/gtest.h>
#include <spdlog/sinks/ostream_sink.h>

#include <cmath>
#include <functional>
#include <map>
#include <sstream>
#include <string>

#include "core/log.h"
#include "tests/support/test_data.h"

namespace station::animation {
namespace {

constexpr double kDeg = M_PI / 180.0;

// One joint of a hand-written skeleton, offsets in H-Anim axes (centimetres, +Y up, faces +Z, left +X).
struct JointSpec {
  std::string name;
  int parent;
  Eigen::Vector3d offset;
  bool endSite = false;
};

// A Daz-named T-pose skeleton (arms horizontal, legs straight down), hips 90 cm above the soles.
std::vector<JointSpec> dazTPose() {
  return {
      {"hip", -1, {0, 90, 0}},          {"abdomen", 0, {0, 12, -2}},     {"chest", 1, {0, 20, 0}},
      {"neck", 2, {0, 22, 0}},          {"head", 3, {0, 10, 2}, true},   {"lCollar", 2, {3, 18, 0}},
      {"lShldr", 5, {14, 0, 0}},        {"lForeArm", 6, {29, 0, 0}},     {"lHand", 7, {26, 0, 0}, true},
      {"rCollar", 2, {-3, 18, 0}},      {"rShldr", 9, {-14, 0, 0}},      {"rForeArm", 10, {-29, 0, 0}},
      {"rHand", 11, {-26, 0, 0}, true}, {"lThigh", 0, {9, 0, 0}},        {"lShin", 13, {0, -42, 0}},
      {"lFoot", 14, {0, -42, 0}},       {"lToe", 15, {0, -6, 14}, true}, {"rThigh", 0, {-9, 0, 0}},
      {"rShin", 17, {0, -42, 0}},       {"rFoot", 18, {0, -42, 0}},      {"rToe", 19, {0, -6, 14}, true},
  };
}

// File axes from H-Anim axes: identity (Y up, faces +Z) or Blender-like Z up, faces -Y.
using AxisMap = std::function<Eigen::Vector3d(const Eigen::Vector3d&)>;
const AxisMap kYUp = [](const Eigen::Vector3d& v) { return v; };
const AxisMap kZUp = [](const Eigen::Vector3d& v) { return Eigen::Vector3d(v.x(), -v.z(), v.y()); };

std::string fmt(const Eigen::Vector3d& v) {
  std::ostringstream s;
  s.precision(10);
  s << v.x() << ' ' << v.y() << ' ' << v.z();
  return s.str();
}

// BVH text: root with 6 channels, joints with 3, all "Zrotation Xrotation Yrotation". frames[f] maps a joint
// name to its (Z, X, Y) rotation in degrees; the root position is the rest hip position plus rootShift.
std::string writeBvh(const std::vector<JointSpec>& joints, const AxisMap& axis,
                     const std::vector<std::map<std::string, Eigen::Vector3d>>& frames,
                     const std::vector<Eigen::Vector3d>& rootShift) {
  std::string text = "HIERARCHY\n";
  std::function<void(int, int)> write = [&](int j, int depth) {
    const std::string pad(static_cast<std::size_t>(depth) * 2, ' ');
    text += pad + (joints[j].parent < 0 ? "ROOT " : "JOINT ") + joints[j].name + "\n" + pad + "{\n";
    text += pad + "  OFFSET " + fmt(joints[j].parent < 0 ? Eigen::Vector3d::Zero() : axis(joints[j].offset)) +
            "\n";
    text += pad + (joints[j].parent < 0
                       ? "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
                       : "  CHANNELS 3 Zrotation Xrotation Yrotation\n");
    for (std::size_t c = 0; c < joints.size(); ++c) {
      if (joints[c].parent == j) write(static_cast<int>(c), depth + 1);
    }
    if (joints[j].endSite) {
      text += pad + "  End Site\n" + pad + "  {\n" + pad + "    OFFSET " +
              fmt(axis(Eigen::Vector3d(0, 0, 5))) + "\n" + pad + "  }\n";
    }
    text += pad + "}\n";
  };
  write(0, 0);
  text += "MOTION\nFrames: " + std::to_string(frames.size()) + "\nFrame Time: 0.0333333\n";
  for (std::size_t f = 0; f < frames.size(); ++f) {
    std::function<void(int)> values = [&](int j) {
      if (joints[j].parent < 0) text += fmt(axis(joints[j].offset + rootShift[f])) + " ";
      const auto it = frames[f].find(joints[j].name);
      text += it == frames[f].end() ? "0 0 0 " : fmt(it->second) + " ";
      for (std::size_t c = 0; c < joints.size(); ++c) {
        if (joints[c].parent == j) values(static_cast<int>(c));
      }
    };
    values(0);
    text += "\n";
  }
  return text;
}

std::vector<Eigen::Vector3d> posedJoints(const Motion& m, std::size_t frame) {
  std::vector<Eigen::Isometry3d> world;
  evaluatePose(hanimSkeleton(), m.frame(frame), m.rootTranslation[frame], world);
  return jointPositions(world);
}

Eigen::Vector3d bone(const std::vector<Eigen::Vector3d>& p, const char* from, const char* to) {
  return (p[*hanimSkeleton().find(to)] - p[*hanimSkeleton().find(from)]).normalized();
}

double angleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) / kDeg;
}

TEST(NameMaps, LookupIsExactThenCaseAndNamespaceInsensitive) {
  const NameMap& cmu = builtinNameMaps()[0];
  EXPECT_EQ(lookupJoint(cmu, "LeftUpLeg"), std::optional<std::string>("l_hip"));
  EXPECT_EQ(lookupJoint(cmu, "mixamorig:leftupleg"), std::optional<std::string>("l_hip"));
  EXPECT_EQ(lookupJoint(cmu, "LHipJoint"), std::optional<std::string>(""));
  EXPECT_FALSE(lookupJoint(cmu, "Tail"));
  // Every mapped H-Anim name exists on the H-Anim skeleton.
  for (const NameMap& map : builtinNameMaps()) {
    for (const auto& [from, to] : map.joints) {
      if (!to.empty()) {
        EXPECT_TRUE(hanimSkeleton().find(to)) << map.name << ": " << from << " -> " << to;
      }
    }
  }
}

TEST(Retarget, TPoseFrameGivesHorizontalArmsAndArmsDownGivesDefault) {
  for (const AxisMap* axis : {&kYUp, &kZUp}) {
    std::vector<std::map<std::string, Eigen::Vector3d>> frames(2);
    // Frame 1 lowers both arms to the sides: about H-Anim +Z by -90 degrees for the left arm. H-Anim +Z is
    // the file's +Z (Zrotation, slot 0 of Z X Y) when Y is up, and the file's -Y (Yrotation negated, slot 2)
    // when Z is up.
    const bool zUp = axis == &kZUp;
    auto about = [&](double deg) { return zUp ? Eigen::Vector3d(0, 0, -deg) : Eigen::Vector3d(deg, 0, 0); };
    frames[1]["lShldr"] = about(-90);
    frames[1]["rShldr"] = about(90);
    const std::string text =
        writeBvh(dazTPose(), *axis, frames, {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()});
    const auto bvh = readBvh(text, "tpose.bvh");
    ASSERT_TRUE(bvh) << bvh.error().message();
    const auto r = retargetBvh(*bvh);
    ASSERT_TRUE(r) << r.error().message();
    EXPECT_EQ(r->report.mapName, "daz");
    EXPECT_TRUE(r->report.unknownJoints.empty());
    EXPECT_TRUE(r->report.axes.row(1).transpose().isApprox((*axis)(Eigen::Vector3d::UnitY())));
    const auto p0 = posedJoints(r->motion, 0);
    EXPECT_LT(angleDeg(bone(p0, "l_shoulder", "l_elbow"), Eigen::Vector3d::UnitX()), 1e-6);
    EXPECT_LT(angleDeg(bone(p0, "l_elbow", "l_wrist"), Eigen::Vector3d::UnitX()), 1e-6);
    EXPECT_LT(angleDeg(bone(p0, "r_shoulder", "r_elbow"), -Eigen::Vector3d::UnitX()), 1e-6);
    EXPECT_LT(angleDeg(bone(p0, "l_hip", "l_knee"), -Eigen::Vector3d::UnitY()), 1e-6);
    // Frame 1: arms straight down, which is almost the H-Anim default (its upper arm leans back 5.6 degrees
    // and its clavicle 5.3 degrees down), so the shoulder's local rotation is small.
    const auto p1 = posedJoints(r->motion, 1);
    EXPECT_LT(angleDeg(bone(p1, "l_shoulder", "l_elbow"), -Eigen::Vector3d::UnitY()), 1e-6);
    EXPECT_LT(angleDeg(bone(p1, "r_elbow", "r_wrist"), -Eigen::Vector3d::UnitY()), 1e-6);
    const Eigen::Quaterniond q = r->motion.frame(1)[*hanimSkeleton().find("l_shoulder")];
    EXPECT_LT(q.angularDistance(Eigen::Quaterniond::Identity()) / kDeg, 12.0);
    // Standing in the rest pose: the root stays at its default height.
    EXPECT_NEAR(r->motion.rootTranslation[0].y(), 0.0, 1e-9);
  }
}

TEST(Retarget, RootMotionIsScaledByLegLength) {
  // 84 cm legs + 6 cm foot vs the H-Anim hip height (0.9124 m): 0.010138 m per file unit. Frame 1 steps 50 cm
  // forward and crouches 10 cm.
  std::vector<std::map<std::string, Eigen::Vector3d>> frames(2);
  const auto bvh = readBvh(
      writeBvh(dazTPose(), kYUp, frames, {Eigen::Vector3d::Zero(), Eigen::Vector3d(0, -10, 50)}), "step.bvh");
  ASSERT_TRUE(bvh) << bvh.error().message();
  const auto r = retargetBvh(*bvh);
  ASSERT_TRUE(r) << r.error().message();
  const double s = r->report.rootScale;
  EXPECT_NEAR(s, 0.9124 / 90, 1e-9);
  EXPECT_NEAR(r->report.bvhLegLength, 84.0, 1e-9);
  EXPECT_NEAR(r->report.bvhHipHeight, 90.0, 1e-9);
  EXPECT_NEAR(r->motion.rootTranslation[1].z() - r->motion.rootTranslation[0].z(), 50 * s, 1e-9);
  EXPECT_NEAR(r->motion.rootTranslation[1].y() - r->motion.rootTranslation[0].y(), -10 * s, 1e-9);
  EXPECT_NEAR(r->motion.rootTranslation[0].x(), 0.0, 1e-12);
  EXPECT_NEAR(r->motion.rootTranslation[0].z(), 0.0, 1e-12);
}

TEST(Retarget, UnknownJointsAreReportedOnceAndIgnored) {
  std::vector<JointSpec> joints = dazTPose();
  joints.push_back({"tail", 0, {0, 0, -10}, true});
  joints.push_back({"tailTip", static_cast<int>(joints.size()) - 1, {0, 0, -10}, true});
  std::vector<std::map<std::string, Eigen::Vector3d>> frames(5);
  for (auto& f : frames)
    f["tail"] = Eigen::Vector3d(10, 20, 30);
  const auto bvh = readBvh(
      writeBvh(joints, kYUp, frames, std::vector<Eigen::Vector3d>(5, Eigen::Vector3d::Zero())), "tail.bvh");
  ASSERT_TRUE(bvh) << bvh.error().message();

  std::ostringstream captured;
  auto sink = std::make_shared<spdlog::sinks::ostream_sink_mt>(captured);
  auto log = logger("animation");
  log->sinks().push_back(sink);
  const auto r = retargetBvh(*bvh);
  log->sinks().pop_back();
  ASSERT_TRUE(r) << r.error().message();

  EXPECT_EQ(r->report.unknownJoints, (std::vector<std::string>{"tail", "tailTip"}));
  const std::string text = captured.str();
  std::size_t mentions = 0;
  for (std::size_t pos = text.find("tailTip"); pos != std::string::npos; pos = text.find("tailTip", pos + 1))
    ++mentions;
  EXPECT_EQ(mentions, 1u) << text;
  // Ignored: the tail's rotation changes nothing; arms still horizontal in every frame.
  for (std::size_t f = 0; f < 5; ++f) {
    EXPECT_LT(angleDeg(bone(posedJoints(r->motion, f), "l_shoulder", "l_elbow"), Eigen::Vector3d::UnitX()),
              1e-6);
  }
}

TEST(Retarget, ErrorsAreClear) {
  std::vector<JointSpec> joints = {{"a", -1, {0, 1, 0}}, {"b", 0, {0, 1, 0}, true}};
  const auto bvh = readBvh(writeBvh(joints, kYUp, {{}}, {Eigen::Vector3d::Zero()}), "blob.bvh");
  ASSERT_TRUE(bvh) << bvh.error().message();
  const auto r = retargetBvh(*bvh);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message().find("joints match the best name map"), std::string::npos)
      << r.error().message();
  RetargetOptions o;
  o.mapName = "klingon";
  const auto r2 = retargetBvh(*bvh, o);
  ASSERT_FALSE(r2);
  EXPECT_NE(r2.error().message().find("unknown name map 'klingon'"), std::string::npos);
}

struct MapCase {
  const char* path;
  const char* map;
  std::size_t minMapped;
  double minScale, maxScale;  // metres per file unit
  Eigen::Vector3d up;         // file's up axis
};

class SharedRetarget : public ::testing::TestWithParam<MapCase> {};

TEST_P(SharedRetarget, ChoosesTheMapAndDetectsAxesAndUnits) {
  const MapCase& c = GetParam();
  STATION_REQUIRE_SHARED(path, c.path);
  const auto bvh = loadBvh(path);
  ASSERT_TRUE(bvh) << bvh.error().message();
  const auto r = retargetBvh(*bvh);
  ASSERT_TRUE(r) << r.error().message();
  EXPECT_EQ(r->report.mapName, c.map);
  EXPECT_GE(r->report.mappedJoints.size(), c.minMapped);
  EXPECT_TRUE(r->report.undrivenLoa1.size() <= 3) << r->report.undrivenLoa1.size();
  EXPECT_GE(r->report.rootScale, c.minScale);
  EXPECT_LE(r->report.rootScale, c.maxScale);
  EXPECT_TRUE(r->report.axes.row(1).transpose().isApprox(c.up)) << r->report.axes;
  EXPECT_EQ(r->motion.frameCount, bvh->frameCount);
  ASSERT_TRUE(r->motion.check()) << r->motion.check().error().message();
}

INSTANTIATE_TEST_SUITE_P(
    Files, SharedRetarget,
    ::testing::Values(
        // CMU cgspeed units are about 0.056 m; the salsa files were rescaled to metres; MakeHuman uses
        // decimetres.
        MapCase{"motion/cmu/cmu_12_01_walk.bvh", "cmu-motionbuilder", 25, 0.045, 0.07,
                Eigen::Vector3d::UnitY()},
        MapCase{"motion/cmu/cmu_60_12_salsa_lead_scaled.bvh", "daz", 35, 0.7, 1.4, Eigen::Vector3d::UnitY()},
        MapCase{"motion/makehuman/walk1.bvh", "makehuman-game", 35, 0.07, 0.14, Eigen::Vector3d::UnitZ()},
        MapCase{"motion/makehuman/tpose.bvh", "makehuman-default", 40, 0.07, 0.14,
                Eigen::Vector3d::UnitZ()}));

TEST(SharedRetargetPose, CmuWalkFrameZeroIsATPoseAndTheWalkGoesForward) {
  STATION_REQUIRE_SHARED(path, "motion/cmu/cmu_12_01_walk.bvh");
  const auto bvh = loadBvh(path);
  ASSERT_TRUE(bvh) << bvh.error().message();
  const auto r = retargetBvh(*bvh);
  ASSERT_TRUE(r) << r.error().message();
  EXPECT_TRUE(r->report.unknownJoints.empty());
  const auto p0 = posedJoints(r->motion, 0);
  // The cgspeed files start with a T-pose calibration frame (arms within a few degrees of horizontal).
  EXPECT_LT(angleDeg(bone(p0, "l_shoulder", "l_elbow"), Eigen::Vector3d::UnitX()), 12.0);
  EXPECT_LT(angleDeg(bone(p0, "r_shoulder", "r_elbow"), -Eigen::Vector3d::UnitX()), 12.0);
  EXPECT_LT(angleDeg(bone(p0, "l_hip", "l_knee"), -Eigen::Vector3d::UnitY()), 8.0);
  EXPECT_NEAR(r->motion.rootTranslation[0].y(), 0.0, 0.05);
  // Walking: the root travels more than 2 m, in the direction the body faces.
  const Motion& m = r->motion;
  const Eigen::Vector3d travel = m.rootTranslation.back() - m.rootTranslation.front();
  EXPECT_GT(Eigen::Vector2d(travel.x(), travel.z()).norm(), 2.0);
  Eigen::Vector3d facing = Eigen::Vector3d::Zero();
  for (std::size_t f = 0; f < m.frameCount; ++f)
    facing += m.frame(f)[0] * Eigen::Vector3d::UnitZ();
  facing.y() = 0;
  EXPECT_GT(facing.normalized().dot(Eigen::Vector3d(travel.x(), 0, travel.z()).normalized()), 0.9);
  // Arms hang down during the walk (frame 100) and the feet stay near the floor.
  const auto p100 = posedJoints(m, 100);
  EXPECT_LT(angleDeg(bone(p100, "l_shoulder", "l_elbow"), -Eigen::Vector3d::UnitY()), 35.0);
  double lowestAnkle = 10;
  for (std::size_t f = 0; f < m.frameCount; f += 4) {
    const auto p = posedJoints(m, f);
    lowestAnkle = std::min(
        {lowestAnkle, p[*hanimSkeleton().find("l_ankle")].y(), p[*hanimSkeleton().find("r_ankle")].y()});
  }
  EXPECT_NEAR(lowestAnkle, hanimSkeleton().centres[*hanimSkeleton().find("l_ankle")].y(), 0.06);
}

TEST(SharedRetargetPose, MakeHumanTPoseGivesHorizontalArms) {
  // tpose.bvh: the rest offsets have the arms 45 degrees down; its single frame raises them to a T.
  STATION_REQUIRE_SHARED(path, "motion/makehuman/tpose.bvh");
  const auto bvh = loadBvh(path);
  ASSERT_TRUE(bvh) << bvh.error().message();
  const auto r = retargetBvh(*bvh);
  ASSERT_TRUE(r) << r.error().message();
  const auto p0 = posedJoints(r->motion, 0);
  EXPECT_LT(angleDeg(bone(p0, "l_shoulder", "l_elbow"), Eigen::Vector3d::UnitX()), 12.0);
  EXPECT_LT(angleDeg(bone(p0, "r_shoulder", "r_elbow"), -Eigen::Vector3d::UnitX()), 12.0);
  EXPECT_LT(angleDeg(bone(p0, "l_knee", "l_ankle"), -Eigen::Vector3d::UnitY()), 8.0);
}

// The CMU salsa clip (Daz names, 120 fps), parsed once; its tests skip without the shared data.
class SalsaClip : public ::testing::Test {
 protected:
  void SetUp() override {
    STATION_REQUIRE_SHARED(path, "motion/cmu/cmu_60_12_salsa_lead_scaled.bvh");
    static const Result<Bvh> parsed = loadBvh(path);
    ASSERT_TRUE(parsed) << parsed.error().message();
    bvh = &*parsed;
  }
  const Bvh* bvh = nullptr;
};

// Largest angle (degrees) of any local rotation of the joints below the wrists over a whole clip.
double largestHandAngle(const Motion& m) {
  const Skeleton& s = hanimSkeleton();
  double largest = 0;
  for (std::size_t j = 1; j < s.size(); ++j) {
    bool inHand = false;
    for (int a = s.parents[j]; a > 0 && !inHand; a = s.parents[static_cast<std::size_t>(a)])
      inHand = s.names[static_cast<std::size_t>(a)] == "l_wrist" ||
               s.names[static_cast<std::size_t>(a)] == "r_wrist";
    if (!inHand) continue;
    for (std::size_t f = 0; f < m.frameCount; ++f)
      largest = std::max(largest, Eigen::AngleAxisd(m.frame(f)[j]).angle() / kDeg);
  }
  return largest;
}

// The CMU Daz files never move their fingers (finger channels constant, 0 but for index2 9.5 degrees), and
// their rest hand has the thumb along the palm. The fingers keep the generic hand's shape; copying the file's
// rest fingers turns them far off.
TEST_F(SalsaClip, FingersThatNeverMoveKeepTheGenericHandShape) {
  RetargetOptions o;
  o.fps = 10;
  const auto kept = retargetBvh(*bvh, o);
  ASSERT_TRUE(kept) << kept.error().message();
  EXPECT_LT(largestHandAngle(kept->motion), 12.0);  // the file's own index2 holds 9.5 degrees
  o.keepTargetHandShape = false;
  const auto copied = retargetBvh(*bvh, o);
  ASSERT_TRUE(copied) << copied.error().message();
  EXPECT_GT(largestHandAngle(copied->motion), 45.0);
}

// Both rest spines stand upright; our curved spine keeps its shape and takes the file's spine motion as
// changes (the dancer's chest turns by 1-15 degrees), instead of being straightened to the file's bones.
TEST_F(SalsaClip, TheSpineKeepsTheGenericCurve) {
  RetargetOptions o;
  o.fps = 10;
  auto meanAngle = [](const Motion& m, const char* joint) {
    const std::size_t j = *hanimSkeleton().find(joint);
    double sum = 0;
    for (std::size_t f = 0; f < m.frameCount; ++f)
      sum += Eigen::AngleAxisd(m.frame(f)[j]).angle() / kDeg;
    return sum / static_cast<double>(m.frameCount);
  };
  const auto kept = retargetBvh(*bvh, o);
  ASSERT_TRUE(kept) << kept.error().message();
  EXPECT_LT(meanAngle(kept->motion, "vt6"), 10.0);
  o.keepTargetSpineShape = false;
  const auto straightened = retargetBvh(*bvh, o);
  ASSERT_TRUE(straightened) << straightened.error().message();
  EXPECT_GT(meanAngle(straightened->motion, "vt6"), 20.0);  // 24 degrees on the default centres
}

// A finger that does move in the file moves the generic finger by the same turn from its rest.
TEST(Retarget, FingerMotionIsAppliedAsAChangeFromTheFileRestHand) {
  std::vector<JointSpec> joints = dazTPose();
  joints[8].endSite = false;  // lHand gets a middle finger with two joints
  joints.push_back({"lMid1", 8, {9, 0, 0}});
  joints.push_back({"lMid2", static_cast<int>(joints.size()) - 1, {4, 0, 1}, true});
  // Frame 0: rest. Frame 1: lMid1 flexed 40 degrees (about the file's Z axis, here H-Anim Z).
  const std::string text = writeBvh(joints, kYUp, {{}, {{"lMid1", Eigen::Vector3d(-40, 0, 0)}}},
                                    {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()});
  const auto bvh = readBvh(text, "hand.bvh");
  ASSERT_TRUE(bvh) << bvh.error().message();
  const auto r = retargetBvh(*bvh);
  ASSERT_TRUE(r) << r.error().message();
  const std::size_t mid1 = *hanimSkeleton().find("l_middle1");
  EXPECT_LT(Eigen::AngleAxisd(r->motion.frame(0)[mid1]).angle() / kDeg, 1.0);
  EXPECT_NEAR(Eigen::AngleAxisd(r->motion.frame(1)[mid1]).angle() / kDeg, 40.0, 1.0);
}

// Twist shared between two joints of the arm: half of `twisted`'s twist about the bone from `from` to `to`
// moves to the other joint, and every joint below keeps its world transform exactly.
struct TwistCase {
  const char* bvhJoint;  // the file joint turned in frame 1
  Eigen::Vector3d zxy;   // its (Z, X, Y) rotation, degrees: X is the arm's axis in the T-pose
  double RetargetOptions::*share;
  const char* option;  // the option's name, as errors give it
  const char* from;    // the bone the twist is about
  const char* to;
  const char* twisted;                 // the joint that gives up half of its twist
  std::vector<const char*> unchanged;  // world transforms equal with and without sharing
};

void PrintTo(const TwistCase& c, std::ostream* os) {
  *os << c.option;
}

class SharedTwist : public ::testing::TestWithParam<TwistCase> {};

TEST_P(SharedTwist, HalfMovesAndEverythingBelowKeepsItsTurn) {
  const TwistCase& c = GetParam();
  const std::string text = writeBvh(dazTPose(), kYUp, {{}, {{c.bvhJoint, c.zxy}}},
                                    {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()});
  const auto bvh = readBvh(text, "twist.bvh");
  ASSERT_TRUE(bvh) << bvh.error().message();
  RetargetOptions kept;
  kept.*c.share = 0;
  const auto r0 = retargetBvh(*bvh, kept);
  const auto r5 = retargetBvh(*bvh);  // default: half
  ASSERT_TRUE(r0 && r5);
  const Skeleton& s = hanimSkeleton();
  const std::size_t from = *s.find(c.from), to = *s.find(c.to), twisted = *s.find(c.twisted);
  const std::size_t other = twisted == from ? to : from;
  const Eigen::Vector3d axis = (s.centres[to] - s.centres[from]).normalized();
  auto twistDeg = [&](const Eigen::Quaterniond& q) {
    return 2 * std::atan2(std::abs(q.vec().dot(axis)), std::abs(q.w())) / kDeg;
  };
  const double whole = twistDeg(r0->motion.frame(1)[twisted]);
  EXPECT_GT(whole, 50.0);
  EXPECT_NEAR(twistDeg(r5->motion.frame(1)[twisted]), whole / 2, 0.5);
  // The other joint changes by exactly a half twist about the bone.
  // (After the parent's rotation, before the child's: both in the frame where the bone is `axis`.)
  const Eigen::Quaterniond q0 = r0->motion.frame(1)[other], q5 = r5->motion.frame(1)[other];
  const Eigen::Quaterniond gained = other == from ? q0.conjugate() * q5 : q5 * q0.conjugate();
  EXPECT_NEAR(Eigen::AngleAxisd(gained).angle() / kDeg, whole / 2, 0.5);
  EXPECT_GT(std::abs(Eigen::AngleAxisd(gained).axis().dot(axis)), 0.999);
  std::vector<Eigen::Isometry3d> w0, w5;
  evaluatePose(s, r0->motion.frame(1), r0->motion.rootTranslation[1], w0);
  evaluatePose(s, r5->motion.frame(1), r5->motion.rootTranslation[1], w5);
  for (const char* j : c.unchanged) {
    const std::size_t k = *s.find(j);
    EXPECT_TRUE(w0[k].isApprox(w5[k], 1e-9)) << j;
  }
  // The bone keeps its direction: only its twist changed.
  EXPECT_LT(((w0[from].linear() * axis) - (w5[from].linear() * axis)).norm(), 1e-9);
  RetargetOptions bad;
  bad.*c.share = 1.5;
  const auto e = retargetBvh(*bvh, bad);
  ASSERT_FALSE(e);
  EXPECT_NE(e.error().message().find(c.option), std::string::npos);
}

INSTANTIATE_TEST_SUITE_P(
    Arm, SharedTwist,
    ::testing::Values(
        // The hand twisted 80 degrees about the forearm and flexed 30 (about the file's Y).
        TwistCase{"lHand",
                  {0, 80, 30},
                  &RetargetOptions::wristTwistToElbow,
                  "wristTwistToElbow",
                  "l_elbow",
                  "l_wrist",
                  "l_wrist",
                  {"l_wrist", "l_middle3", "l_thumb3"}},
        // The upper arm twisted 70 degrees about itself and raised 20 (about the file's Z).
        TwistCase{"lShldr",
                  {20, 70, 0},
                  &RetargetOptions::shoulderTwistToElbow,
                  "shoulderTwistToElbow",
                  "l_shoulder",
                  "l_elbow",
                  "l_shoulder",
                  {"l_elbow", "l_wrist", "l_middle3"}}));

// The salsa dancer turns the head up to 75 degrees; most of the turn about the vertical moves from the skull
// base to vc2, and the head's orientation stays the same in every frame.
TEST_F(SalsaClip, HeadTurnsMostlyAtTheAtlantoAxialJoint) {
  RetargetOptions o;
  o.fps = 10;
  o.headTwistToNeck = 0;
  const auto r0 = retargetBvh(*bvh, o);
  o.headTwistToNeck = RetargetOptions{}.headTwistToNeck;  // the default
  const auto r = retargetBvh(*bvh, o);
  ASSERT_TRUE(r0 && r);
  const Skeleton& s = hanimSkeleton();
  const std::size_t head = *s.find("skullbase");
  auto yawDeg = [](const Eigen::Quaterniond& q) {
    return 2 * std::atan2(std::abs(q.y()), std::abs(q.w())) / kDeg;
  };
  double before = 0, after = 0;
  std::vector<Eigen::Isometry3d> w0, w;
  for (std::size_t f = 0; f < r->motion.frameCount; ++f) {
    before += yawDeg(r0->motion.frame(f)[head]);
    after += yawDeg(r->motion.frame(f)[head]);
    evaluatePose(s, r0->motion.frame(f), r0->motion.rootTranslation[f], w0);
    evaluatePose(s, r->motion.frame(f), r->motion.rootTranslation[f], w);
    ASSERT_TRUE(w0[head].linear().isApprox(w[head].linear(), 1e-9)) << "frame " << f;
  }
  EXPECT_GT(before, 5.0 * static_cast<double>(r->motion.frameCount));  // the clip turns the head
  EXPECT_LT(after, 0.3 * before);
}

TEST_F(SalsaClip, ResamplingKeepsTheDuration) {
  RetargetOptions o;
  o.fps = 30;
  const auto r = retargetBvh(*bvh, o);
  ASSERT_TRUE(r) << r.error().message();
  const double original = static_cast<double>(bvh->frameCount - 1) / bvh->fps();
  EXPECT_DOUBLE_EQ(r->motion.fps, 30.0);
  EXPECT_NEAR(r->motion.durationSeconds(), original, 0.5 / 30);
  EXPECT_NEAR(static_cast<double>(r->motion.frameCount), original * 30 + 1, 1.0);
}

}  // namespace
}  // namespace station::animation
