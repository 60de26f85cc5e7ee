// Posture of photo-cloning on the built-in visitor in several postures: arm abduction 20-45 degrees,
// elbows bent 0-30 degrees, legs apart. The fitted skeleton's arm angles must follow the sim's true joints.
#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "fitting/photo/photo_clone.h"
#include "sim/booth.h"
#include "tests/fitting/photo/arm_angles.h"

namespace station::photo {
namespace {

struct PostureCase {
  double abductionDeg;  // the built-in visitor's A-pose angle
  double elbowDeg;      // sim l_elbow / r_elbow flexion
  double hipDeg;        // sim l_hip / r_hip abduction
};

// Hip abduction of a skeleton: hip -> knee from straight down in the front plane, degrees.
double legAngle(const std::map<std::string, Vec3>& joints, int side) {
  const std::string p = side > 0 ? "l_" : "r_";
  const Vec3 d = joints.at(p + "knee") - joints.at(p + "hip");
  return std::atan2(side * d.x(), -d.y()) * 180.0 / M_PI;
}

// The built-in visitor in posture `c` in a photo-only booth (a small probe head the sim needs).
Result<std::shared_ptr<sim::SimBooth>> postureBooth(const PostureCase& c) {
  sim::SimOptions o;
  o.body.source = sim::BodySource::kBuiltin;
  o.body.builtinArmAbductionDeg = c.abductionDeg;
  o.body.builtinGridMetres = 0.02;
  if (c.elbowDeg != 0)
    o.body.pose = {sim::singleRotation("l_elbow", c.elbowDeg), sim::singleRotation("r_elbow", c.elbowDeg)};
  if (c.hipDeg != 0) {
    o.body.pose.push_back(sim::singleRotation("l_hip", c.hipDeg));
    o.body.pose.push_back(sim::singleRotation("r_hip", c.hipDeg));
  }
  o.rig.preset = sim::RigPreset::kNone;
  o.rig.extraHeads.push_back(sim::makeHead("probe", {0, 1, 2}, {0, 1, 0}, 64, 48, 58, 0.4, 3.0));
  return sim::SimBooth::create(o);
}

// The booth's front and left photos as photoClone takes them; empty when a photo or plate fails.
std::vector<PhotoView> frontAndLeft(const sim::SimBooth& booth) {
  std::vector<PhotoView> views;
  for (std::size_t i = 0; i < booth.rig().photos.size(); ++i) {
    const std::string& name = booth.rig().photos[i].name;
    if (name != "body_front" && name != "body_left") continue;
    auto photo = booth.photo(i);
    auto plate = booth.backgroundPlate(i);
    if (!photo || !plate) return {};
    PhotoView v;
    v.name = name;
    v.camera = booth.rig().photos[i].camera;
    v.image = **photo;
    v.plate = *plate;
    views.push_back(std::move(v));
  }
  return views;
}

class PhotoPosture : public ::testing::TestWithParam<PostureCase> {};

TEST_P(PhotoPosture, ArmsElbowsAndLegsFollowTheTrueJoints) {
  const body::GenericBody& generic = body::buildGenericBody();
  {
    const PostureCase& c = GetParam();
    SCOPED_TRACE("abduction " + std::to_string(c.abductionDeg) + ", elbow " + std::to_string(c.elbowDeg) +
                 ", hip " + std::to_string(c.hipDeg));
    auto booth = postureBooth(c);
    ASSERT_TRUE(booth) << booth.error().message();
    const std::vector<PhotoView> views = frontAndLeft(**booth);
    ASSERT_EQ(views.size(), 2u);
    PhotoOptions options;
    options.texture = false;
    options.fitFace = false;
    auto r = photoClone(generic, views, options);
    ASSERT_TRUE(r) << r.error().message();
    std::map<std::string, Vec3> fitted, truth;
    for (const SkeletonPoint& p : r->features.skeleton)
      fitted[p.name] = p.position;
    for (const sim::NamedPoint& p : (*booth)->body().joints)
      truth[p.name] = p.position;
    for (int side : {1, -1}) {
      const auto t = testing::armAngles(truth, side), f = testing::armAngles(fitted, side);
      ASSERT_TRUE(t && f);
      std::printf(
          "%s arm: abduction true %.1f fitted %.1f, elbow true %.1f fitted %.1f, hip true %.1f fitted %.1f\n",
          side > 0 ? "left" : "right", t->abductionDeg, f->abductionDeg, t->flexionDeg, f->flexionDeg,
          legAngle(truth, side), legAngle(fitted, side));
      EXPECT_NEAR(f->abductionDeg, t->abductionDeg, 8.0) << (side > 0 ? "left" : "right") << " shoulder";
      EXPECT_NEAR(f->flexionDeg, t->flexionDeg, 10.0) << (side > 0 ? "left" : "right") << " elbow";
      EXPECT_NEAR(legAngle(fitted, side), legAngle(truth, side), 6.0)
          << (side > 0 ? "left" : "right") << " hip";
    }
  }
}

// 20 degrees straight, 30 degrees with a 15 degree bend and legs apart (the case that put one arm
// horizontal and the other inside the body), 45 degrees with a 30 degree bend.
INSTANTIATE_TEST_SUITE_P(Postures, PhotoPosture,
                         ::testing::Values(PostureCase{20, 0, 0}, PostureCase{30, 15, 6},
                                           PostureCase{45, 30, 0}));

std::size_t armWarnings(const std::vector<std::string>& warnings) {
  std::size_t n = 0;
  for (const std::string& w : warnings)
    n += w.find("arm hangs") != std::string::npos ? 1 : 0;
  return n;
}

// Photo-cloning (no texture, no face fit) of the posture booth's visitor with both arms abducted by `deg`,
// from its front and left photos.
Result<PhotoCloneResult> cloneWithArmsOut(double deg, bool viewsOfScan = false) {
  STATION_ASSIGN_OR_RETURN(const std::shared_ptr<sim::SimBooth> booth, postureBooth({deg, 0, 0}));
  const std::vector<PhotoView> views = frontAndLeft(*booth);
  if (views.size() != 2)
    return Error(ErrorCode::kInternal, "the posture booth gave " + std::to_string(views.size()) +
                                           " of its front and left photos, not 2");
  PhotoOptions options;
  options.texture = false;
  options.fitFace = false;
  options.viewsOfScan = viewsOfScan;
  return photoClone(body::buildGenericBody(), views, options);
}

// A visitor with the arms against the body (Jin, imported, stands so): the operator is told, per arm, to
// have them held away from the body; arms held 30 degrees out get no such warning.
TEST(PhotoPostureWarnings, ArmsAgainstTheBodyAreReportedPerArm) {
  auto r = cloneWithArmsOut(4);
  ASSERT_TRUE(r) << r.error().message();
  EXPECT_EQ(armWarnings(r->warnings), 2u) << "posture l " << r->features.posture.lShoulderAbductionDeg
                                          << " r " << r->features.posture.rShoulderAbductionDeg;
  for (const std::string& w : r->warnings) {
    if (w.find("arm hangs") != std::string::npos) {
      EXPECT_NE(w.find("ask the visitor"), std::string::npos) << w;
    }
  }
  auto a = cloneWithArmsOut(30);
  ASSERT_TRUE(a) << a.error().message();
  EXPECT_EQ(armWarnings(a->warnings), 0u);
  // Views rendered of a scan file: the advice is about the scan, there is no visitor to ask.
  auto s = cloneWithArmsOut(4, true);
  ASSERT_TRUE(s) << s.error().message();
  EXPECT_EQ(armWarnings(s->warnings), 2u);
  for (const std::string& w : s->warnings) {
    if (w.find("arm hangs") == std::string::npos) continue;
    EXPECT_NE(w.find("front view of the scan"), std::string::npos) << w;
    EXPECT_EQ(w.find("visitor"), std::string::npos) << w;
  }
}

}  // namespace
}  // namespace station::photo
