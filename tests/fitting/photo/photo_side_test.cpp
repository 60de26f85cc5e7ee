// The torso's depth profile of a photo-cloned visitor against the true body's, in the side view's
// direction: the contour fit measures each contour's side silhouette edge on the line through the
// contour's extreme vertex, not through its centre. The upper torso's and the neck's contours slope by
// several cm front to back (t1: the front extreme 2-3 cm above the centre, the back one 2-6 cm below), so at
// the centre's height the edge was the wrong one: the upper chest ended up 4-15 mm behind the visitor's
// (male_heavy_short) and the side silhouette IoU lost ~0.013 on the photo bench. MakeHuman male_heavy_short
// in the photo bench's framing, A-pose; no texture, face or hand fit (fast).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "fitting/avatar/avatar.h"
#include "fitting/photo/photo_clone.h"
#include "fitting/photo/raster.h"
#include "sim/booth.h"
#include "tests/fitting/photo/booth_views.h"
#include "tests/support/test_data.h"

namespace station::photo {
namespace {

// Front (max z) and back (min z) of a mesh's cross-section at height y, over the triangles `keep` accepts
// and the crossing points with |x| < halfWidth (the torso's middle strip: no arms).
template <typename Keep>
std::pair<double, double> depthAt(const Mesh& m, double y, double halfWidth, Keep keep) {
  double front = -std::numeric_limits<double>::infinity(), back = std::numeric_limits<double>::infinity();
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    if (!keep(t)) continue;
    for (int e = 0; e < 3; ++e) {
      const Vec3& a = m.positions[m.triangles[t][e]];
      const Vec3& b = m.positions[m.triangles[t][(e + 1) % 3]];
      const double da = a.y() - y, db = b.y() - y;
      if ((da < 0) == (db < 0)) continue;
      const Vec3 p = a + (da / (da - db)) * (b - a);
      if (std::abs(p.x()) >= halfWidth) continue;
      front = std::max(front, p.z());
      back = std::min(back, p.z());
    }
  }
  return {front, back};
}

TEST(PhotoSide, UpperTorsoDepthFollowsTheSideSilhouette) {
  STATION_REQUIRE_SHARED(base, "bodies/makehuman/base.obj");
  const testing::MakeHumanClone c = testing::cloneMakeHuman(base.parent_path(), "male_heavy_short", false);
  ASSERT_TRUE(c.error.empty()) << c.error;
  const body::GenericBody& generic = body::buildGenericBody();
  const Mesh& truth = c.booth->body().mesh;
  double shoulderY = 0;
  for (const sim::NamedPoint& j : c.booth->body().joints)
    if (j.name == "l_shoulder") shoulderY = j.position.y();
  ASSERT_GT(shoulderY, 1.0);
  // The avatar's trunk and neck triangles only (segments up to c2: no arms, shoulders or head).
  auto trunk = [&](std::size_t t) { return generic.triangleSegment[t] <= 21; };
  auto all = [](std::size_t) { return true; };
  // From 20 cm below the shoulder joints to 6 cm above them: the upper chest, the shoulder blades and the
  // base of the neck.
  double sum = 0, worst = 0;
  int n = 0;
  for (double y = shoulderY - 0.20; y <= shoulderY + 0.06; y += 0.01) {
    const auto [af, ab] = depthAt(c.mesh, y, 0.09, trunk);
    const auto [tf, tb] = depthAt(truth, y, 0.09, all);
    if (!std::isfinite(af) || !std::isfinite(tf)) continue;
    sum += std::abs(af - tf) + std::abs(ab - tb);
    worst = std::max({worst, std::abs(af - tf), std::abs(ab - tb)});
    n += 2;
  }
  ASSERT_GT(n, 30);
  // And the side view's IoU as the photo bench measures it.
  double iou = 0;
  for (const ViewSilhouette& s : c.clone.silhouettes)
    for (const PhotoView& v : c.views)
      if (s.view == "left" && v.name == "body_left") iou = maskIoU(meshSilhouette(c.mesh, v.camera), s.mask);
  std::printf("upper torso depth: mean %.1f mm, worst %.1f mm over %d edges; side IoU %.4f\n",
              1000.0 * sum / n, 1000.0 * worst, n, iou);
  // Measured 1.2 mm mean, 4.6 mm worst, IoU 0.882 (hands not turned); the centre-height edges gave 4.3 mm,
  // 15.4 mm and 0.870.
  EXPECT_LT(sum / n, 0.0028) << "mean depth error of the upper torso's front and back";
  EXPECT_LT(worst, 0.009) << "worst depth error of the upper torso's front and back";
  // 0.872: with the generic body nudged by 0.5 mm (photo_posture_stability_test's fields) main fd5107b gave
  // 0.866-0.868 (0.880 unnudged), the stable posture estimate 0.874-0.876.
  EXPECT_GT(iou, 0.872) << "side silhouette IoU";
}

}  // namespace
}  // namespace station::photo
