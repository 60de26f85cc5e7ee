// Joint centres of a photo-cloned MakeHuman visitor (male_average, A-pose) against the sim's true skeleton:
// the upper arm hangs in the front plane (the generic's rest arm leans back 8 degrees; before, the elbow sat
// 2.6 cm farther behind the shoulder than the visitor's and the hands' reach was read as 17 degrees too much
// elbow flexion), the elbow flexion compares the reach of the arm as the rough fit scales it, and the hips
// sit at mid-depth of the body (before: 43 mm in front).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <string>

#include "fitting/avatar/avatar.h"
#include "fitting/hanim/hanim.h"
#include "fitting/photo/photo_clone.h"
#include "sim/booth.h"
#include "tests/fitting/photo/arm_angles.h"
#include "tests/fitting/photo/booth_views.h"
#include "tests/support/test_data.h"

namespace station::photo {
namespace {

TEST(PhotoJoints, ArmsAndHipsOfAMakeHumanVisitor) {
  STATION_REQUIRE_SHARED(base, "bodies/makehuman/base.obj");
  const body::GenericBody& generic = body::buildGenericBody();
  const sim::SimOptions o = testing::makeHumanPhotoBooth(base.parent_path(), "male_average");
  auto booth = sim::SimBooth::create(o);
  ASSERT_TRUE(booth) << booth.error().message();
  PhotoOptions options;
  options.texture = false;
  options.fitFace = false;
  options.fitHands = false;  // turns the hands about the wrists: no joint centre moves
  auto r = photoClone(generic, testing::viewsOf(**booth), options);
  ASSERT_TRUE(r) << r.error().message();
  std::map<std::string, Vec3> fitted, truth;
  for (const SkeletonPoint& p : r->features.skeleton)
    fitted[p.name] = p.position;
  for (const sim::NamedPoint& t : (*booth)->body().joints)
    truth[t.name] = t.position;
  for (const char* name :
       {"l_shoulder", "l_elbow", "l_wrist", "l_hip", "r_shoulder", "r_elbow", "r_wrist", "r_hip"}) {
    ASSERT_TRUE(fitted.count(name) && truth.count(name)) << name;
  }
  double sum = 0;
  int n = 0;
  for (const auto& [name, t] : truth) {
    if (!fitted.count(name)) continue;
    sum += (fitted[name] - t).norm();
    ++n;
  }
  ASSERT_GT(n, 10);
  std::printf("mean joint error %.1f mm over %d joints\n", 1000.0 * sum / n, n);
  EXPECT_LT(sum / n, 0.032) << "mean joint error (before: 36 mm)";
  for (const char* side : {"l_", "r_"}) {
    const std::string s = side;
    const auto ta = testing::armAngles(truth, s == "l_" ? 1 : -1);
    const auto fa = testing::armAngles(fitted, s == "l_" ? 1 : -1);
    ASSERT_TRUE(ta && fa);
    // The elbow's depth relative to the shoulder: how far the upper arm swings forward or back.
    const double swingFit = fitted[s + "elbow"].z() - fitted[s + "shoulder"].z();
    const double swingTrue = truth[s + "elbow"].z() - truth[s + "shoulder"].z();
    const double shoulderDz = fitted[s + "shoulder"].z() - truth[s + "shoulder"].z();
    const double hipDz = fitted[s + "hip"].z() - truth[s + "hip"].z();
    std::printf(
        "%sarm: flexion true %.1f fitted %.1f deg; elbow - shoulder depth true %.0f fitted %.0f mm; "
        "shoulder dz %.0f mm, hip dz %.0f mm\n",
        side, ta->flexionDeg, fa->flexionDeg, 1000 * swingTrue, 1000 * swingFit, 1000 * shoulderDz,
        1000 * hipDz);
    EXPECT_NEAR(fa->flexionDeg, ta->flexionDeg, 14.0) << s << "elbow flexion (before: 17 degrees too much)";
    EXPECT_NEAR(swingFit, swingTrue, 0.015) << s << "upper arm's forward swing (before: 2.6 cm back)";
    EXPECT_LT(std::abs(hipDz), 0.030) << s << "hip depth (before: 43 mm in front)";
  }
}

}  // namespace
}  // namespace station::photo
