// Feet and hands of a photo-cloned visitor in the side view (session 8). In a side view the far foot shows
// above the near one (the perspective lifts it): the near foot's top edge there is the far foot's, so each
// foot's top is now fitted in the other side view (where it is the far foot) instead of being stretched up
// to the other foot; and the thumb's turn about its base searches from several starts (one descent from no
// turn left the thumbs sticking up above the hands in the side views). MakeHuman female_slim_tall in the
// photo bench's framing, A-pose; no texture or face fit (fast).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>

#include "fitting/avatar/avatar.h"
#include "fitting/hanim/hanim.h"
#include "fitting/photo/photo_clone.h"
#include "fitting/photo/raster.h"
#include "sim/booth.h"
#include "tests/fitting/photo/booth_views.h"
#include "tests/support/test_data.h"

namespace station::photo {
namespace {

// IoU of two masks over the pixels of the box [x0, x1) x [y0, y1) (clipped to the image).
double boxIoU(const ImageGray8& a, const ImageGray8& b, int x0, int y0, int x1, int y1) {
  long both = 0, either = 0;
  for (int y = std::max(0, y0); y < std::min(a.height(), y1); ++y) {
    for (int x = std::max(0, x0); x < std::min(a.width(), x1); ++x) {
      const bool p = a.at(x, y) != 0, q = b.at(x, y) != 0;
      both += p && q;
      either += p || q;
    }
  }
  return either ? static_cast<double>(both) / either : 0.0;
}

TEST(PhotoExtremities, FeetAndHandsMatchTheSideView) {
  STATION_REQUIRE_SHARED(base, "bodies/makehuman/base.obj");
  const testing::MakeHumanClone clone = testing::cloneMakeHuman(base.parent_path(), "female_slim_tall", true);
  ASSERT_TRUE(clone.error.empty()) << clone.error;
  const PhotoView* left = nullptr;
  for (const PhotoView& v : clone.views)
    if (v.name == "body_left") left = &v;
  ASSERT_NE(left, nullptr);
  const ImageGray8* photo = nullptr;
  for (const ViewSilhouette& s : clone.clone.silhouettes)
    if (s.view == "left") photo = &s.mask;
  ASSERT_NE(photo, nullptr);
  const CameraModel& cam = left->camera;
  const ImageGray8 avatarMask = meshSilhouette(clone.mesh, cam);
  // The feet: the image rows below 12 cm above the floor at the body's middle (both feet, the far one
  // higher in the image).
  const auto ankleRow = cam.project(Vec3(0, 0.12, 0));
  ASSERT_TRUE(ankleRow);
  const double feet = boxIoU(avatarMask, *photo, 0, static_cast<int>(ankleRow->y()), cam.width, cam.height);
  // The hands: a box 0.2 m either way around each true wrist (both hands overlap in the side view).
  double hands = 1.0;
  for (const sim::NamedPoint& j : clone.booth->body().joints) {
    if (j.name != "l_wrist" && j.name != "r_wrist") continue;
    const auto c = cam.project(j.position);
    const auto e = cam.project(j.position + Vec3(0, 0, 0.2));
    ASSERT_TRUE(c && e);
    const int half = static_cast<int>((*e - *c).norm());
    hands = std::min(
        hands, boxIoU(avatarMask, *photo, static_cast<int>(c->x()) - half, static_cast<int>(c->y()) - half,
                      static_cast<int>(c->x()) + half, static_cast<int>(c->y()) + half));
  }
  const double side = maskIoU(avatarMask, *photo);
  std::printf("side view IoU: feet %.4f, hands %.4f (worse box), whole %.4f\n", feet, hands, side);
  // Measured: feet 0.8958, hands 0.8909, whole 0.9246; session 7's code gave 0.9013, 0.8586 and 0.9113 (on
  // this body the feet band itself does not gain: the far foot's top does, the toes lose a little; over
  // the photo bench's 12 cases the side view gains 0.0027, 0.0009 of it from the feet and ankles).
  EXPECT_GT(feet, 0.885) << "side view IoU over the feet";
  EXPECT_GT(hands, 0.875) << "side view IoU around the hands";
  EXPECT_GT(side, 0.918) << "side view IoU";
}

// male_heavy_short holds its forearms 47 degrees forward, and the posture estimate reads them a few degrees
// more bent. The hands used to be scaled by the front view's wrist-to-fingertip distance (the hand
// foreshortened) over the posed generic's: they came out 1.3-1.5 times the visitor's, and with the visitor
// turned by a degree the refinement no longer found them on the scan. They follow the arm now. Measured
// (mean distance of the hands' skin to the truth, left / right): 15.8 / 9.7 mm before, 5.3 / 6.6 mm now.
TEST(PhotoExtremities, HandsKeepTheArmsProportion) {
  STATION_REQUIRE_SHARED(base, "bodies/makehuman/base.obj");
  const testing::MakeHumanClone clone = testing::cloneMakeHuman(base.parent_path(), "male_heavy_short", true);
  ASSERT_TRUE(clone.error.empty()) << clone.error;
  const body::GenericBody& generic = body::buildGenericBody();
  for (const char* side : {"l_", "r_"}) {
    const int wrist = *hanim::jointIndex(std::string(side) + "wrist");
    std::vector<Eigen::Vector3f> hand;
    for (std::size_t seg = 0; seg < generic.segments.size(); ++seg)
      if (hanim::isAncestorOrSelf(wrist, static_cast<int>(seg)))
        for (std::uint32_t v : generic.segments[seg].vertices)
          hand.push_back(clone.mesh.positions[v].cast<float>());
    ASSERT_GT(hand.size(), 100u);
    std::vector<ClosestPoint> closest(hand.size());
    clone.booth->caster().closestPoints(hand, 1.0f, closest);
    double sum = 0;
    for (const ClosestPoint& c : closest) {
      ASSERT_TRUE(c.found());
      sum += c.distance;
    }
    const double mean = sum / static_cast<double>(hand.size());
    std::printf("%shand: skin %.1f mm from the truth on average\n", side, 1e3 * mean);
    EXPECT_LT(mean, 0.009) << side << "hand's skin against the truth";
  }
}

}  // namespace
}  // namespace station::photo
