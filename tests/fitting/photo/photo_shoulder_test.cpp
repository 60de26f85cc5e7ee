// The shoulders' tops of a photo-cloned visitor (session 12). Torso contours are horizontal rings fitted
// across, so nothing set the height of the shoulder's top between the neck and the acromion; the range heads
// see no shoulder top either, and the generic body's slope stayed in the avatar (MakeHuman base: 18 mm too
// high by the neck, 17 mm too low by the acromion). fitShoulderTops moves it onto the front silhouette's
// upper edge. Compared here: the highest point of the shoulder at each x (what the front view's outline
// shows), clone against truth, MakeHuman base in the photo bench's framing, A-pose.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "core/raycast/ray_caster.h"
#include "tests/fitting/photo/booth_views.h"
#include "tests/support/test_data.h"

namespace station::photo {
namespace {

// The highest surface point at x over depths z in [-0.16, 0.06] (5 mm steps), by rays cast down from 2 m,
// below `ceiling` (the head and neck stand above the shoulder). NaN when no ray hits.
double topAt(const RayCaster& caster, double x, double ceiling) {
  double top = -std::numeric_limits<double>::infinity();
  for (double z = -0.16; z <= 0.06 + 1e-9; z += 0.005) {
    Ray ray;
    ray.origin = Eigen::Vector3f(static_cast<float>(x), static_cast<float>(ceiling), static_cast<float>(z));
    ray.direction = -Eigen::Vector3f::UnitY();
    ray.tFar = 0.3f;
    const Hit hit = caster.closestHit(ray);
    if (hit.hit()) top = std::max(top, ceiling - static_cast<double>(hit.t));
  }
  return std::isfinite(top) ? top : std::numeric_limits<double>::quiet_NaN();
}

struct Profile {
  double meanAbs = 0, maxAbs = 0;
};

// Clone against truth over both shoulders, every centimetre from 10 cm out (base's neck side is at 8.5 cm)
// to 1 cm inside the clone's shoulder joint; rays from 12 cm above that joint (under the head).
Profile shoulderProfile(const testing::MakeHumanClone& c) {
  Profile out;
  auto clone = RayCaster::build(c.mesh);
  if (!clone) return {1, 1};
  int n = 0;
  for (const char* name : {"l_shoulder", "r_shoulder"}) {
    const auto joint = std::find_if(c.clone.features.skeleton.begin(), c.clone.features.skeleton.end(),
                                    [&](const SkeletonPoint& p) { return p.name == name; });
    EXPECT_NE(joint, c.clone.features.skeleton.end()) << name;
    if (joint == c.clone.features.skeleton.end()) continue;
    const double s = joint->position.x() > 0 ? 1.0 : -1.0, ceiling = joint->position.y() + 0.12;
    for (double a = 0.10; a <= s * joint->position.x() - 0.01 + 1e-9; a += 0.01) {
      const double truth = topAt(c.booth->caster(), s * a, ceiling), fit = topAt(*clone, s * a, ceiling);
      if (!std::isfinite(truth) || !std::isfinite(fit)) continue;
      const double d = std::abs(fit - truth);
      out.meanAbs += d;
      out.maxAbs = std::max(out.maxAbs, d);
      ++n;
    }
  }
  EXPECT_GE(n, 10);
  if (n > 0) out.meanAbs /= n;
  return out;
}

TEST(PhotoShoulders, TopsFollowTheFrontSilhouette) {
  STATION_REQUIRE_SHARED(base, "bodies/makehuman/base.obj");
  const testing::MakeHumanClone fitted = testing::cloneMakeHuman(base.parent_path(), "base", true, true);
  ASSERT_TRUE(fitted.error.empty()) << fitted.error;
  const testing::MakeHumanClone kept = testing::cloneMakeHuman(base.parent_path(), "base", true, false);
  ASSERT_TRUE(kept.error.empty()) << kept.error;
  const Profile with = shoulderProfile(fitted), without = shoulderProfile(kept);
  std::printf(
      "shoulder tops against the truth: mean %.1f / largest %.1f mm (the generic slope: %.1f / %.1f)\n",
      1e3 * with.meanAbs, 1e3 * with.maxAbs, 1e3 * without.meanAbs, 1e3 * without.maxAbs);
  // Measured: 4.9 / 13.5 mm fitted (the largest by the neck, where the silhouette's edge curves up into it),
  // 12.6 / 24.6 mm with the generic slope.
  EXPECT_LT(with.meanAbs, 0.007);
  EXPECT_LT(with.maxAbs, 0.018);
  EXPECT_LT(with.meanAbs, 0.6 * without.meanAbs);
  EXPECT_GT(without.maxAbs, 0.02);  // the comparison sees the slope the fit corrects
}

}  // namespace
}  // namespace station::photo
