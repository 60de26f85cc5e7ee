// Stability of photo-cloning's posture: a sub-millimetre change of its inputs that changes nothing real
// (the generic body's vertices moved by a smooth 0.5 mm field, the photo cameras moved by 0.5 mm) must move
// the posture found by a small fraction of a degree. Before the posed generic body was measured at sub-cell
// phases (and the elbow's correction damped, the iteration's estimates averaged), such nudges moved
// male_heavy_short's elbows by up to 2.6 degrees and its shoulders by 0.4 (the detector's 4 mm cells made the
// estimate a staircase of its inputs, and the elbow's iteration oscillated by +-5 degrees when it stopped).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "fitting/photo/photo_clone.h"
#include "sim/booth.h"
#include "tests/fitting/photo/booth_views.h"
#include "tests/support/test_data.h"

namespace station::photo {
namespace {

// The posture angles compared, with their names.
std::vector<std::pair<std::string, double>> anglesOf(const Posture& q) {
  return {
      {"l_shoulder_abduction", q.lShoulderAbductionDeg}, {"r_shoulder_abduction", q.rShoulderAbductionDeg},
      {"l_elbow_flexion", q.lElbowFlexionDeg},           {"r_elbow_flexion", q.rElbowFlexionDeg},
      {"l_elbow_outward", q.lElbowOutwardDeg},           {"r_elbow_outward", q.rElbowOutwardDeg},
      {"l_hip_abduction", q.lHipAbductionDeg},           {"r_hip_abduction", q.rHipAbductionDeg}};
}

// The largest change of any posture angle between a and b, degrees; prints every change.
double largestChange(const Posture& a, const Posture& b, const std::string& what) {
  const auto pa = anglesOf(a), pb = anglesOf(b);
  double worst = 0;
  std::printf("%s:", what.c_str());
  for (std::size_t i = 0; i < pa.size(); ++i) {
    const double d = pb[i].second - pa[i].second;
    std::printf(" %s %+.3f", pa[i].first.c_str(), d);
    worst = std::max(worst, std::abs(d));
  }
  std::printf(" (largest %.3f deg)\n", worst);
  return worst;
}

// The generic body with every vertex moved by a smooth field of at most `amplitude` metres: seed 0 a
// uniform shift, others slow sines of the position (wavelengths over 2.5 m: the body's proportions change by
// less than 0.15 %, so the arm's length by under a millimetre). Coincident seam vertices move together.
body::GenericBody nudged(const body::GenericBody& generic, int seed, double amplitude) {
  body::GenericBody out = generic;
  const double k = 1.0 + 0.5 * seed;  // rad/m
  for (Vec3& p : out.skin.positions) {
    const Vec3 d = seed == 0 ? Vec3(1, -1, 1)
                             : Vec3(std::sin(k * p.y() + 0.7 * seed), std::sin(k * p.z() + 1.3 * seed + 1.0),
                                    std::sin(k * p.x() + 2.1 * seed + 2.0));
    p += amplitude / std::sqrt(3.0) * d;
  }
  return out;
}

PhotoOptions fastOptions() {
  PhotoOptions options;
  options.texture = false;
  options.fitFace = false;
  options.fitHands = false;  // turns the hands at the wrists, after the posture: nothing here depends on it
  return options;
}

TEST(PhotoPostureStability, HalfAMillimetreMovesThePostureByLittle) {
  STATION_REQUIRE_SHARED(base, "bodies/makehuman/base.obj");
  const body::GenericBody& generic = body::buildGenericBody();
  auto booth = sim::SimBooth::create(testing::makeHumanPhotoBooth(base.parent_path(), "male_heavy_short"));
  ASSERT_TRUE(booth) << booth.error().message();
  const std::vector<PhotoView> views = testing::viewsOf(**booth);
  auto reference = photoClone(generic, views, fastOptions());
  ASSERT_TRUE(reference) << reference.error().message();
  const Posture& q0 = reference->features.posture;
  double worst = 0;
  for (int seed = 0; seed < 3; ++seed) {
    auto r = photoClone(nudged(generic, seed, 0.0005), views, fastOptions());
    ASSERT_TRUE(r) << r.error().message();
    worst = std::max(worst, largestChange(q0, r->features.posture, "generic nudge " + std::to_string(seed)));
  }
  // The photo cameras (all of them, as the booth's calibration would) 0.5 mm to the side and up.
  for (const Vec3& move : {Vec3(0.0005, 0, 0), Vec3(0, 0.0005, 0)}) {
    std::vector<PhotoView> moved = views;
    for (PhotoView& v : moved)
      v.camera.worldFromCamera.translation() += move;
    auto r = photoClone(generic, moved, fastOptions());
    ASSERT_TRUE(r) << r.error().message();
    worst = std::max(worst, largestChange(q0, r->features.posture,
                                          "cameras moved " + std::to_string(1000 * move.x()) + ", " +
                                              std::to_string(1000 * move.y()) + " mm"));
  }
  EXPECT_LT(worst, 0.25) << "largest posture change under a 0.5 mm nudge, degrees (before: 2.6)";
}

}  // namespace
}  // namespace station::photo
