// View orientation checks: toes forward in the side view, the face in the front view.
#include "fitting/photo/view_checks.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>

namespace station::photo {
namespace {

std::string cm(double metres) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f cm", metres * 100.0);
  return buf;
}

// Mean colour of the middle half (in width) of the silhouette's rows between fractions lo and hi of its
// height from the top; nullopt when nothing is inside.
std::optional<Eigen::Vector3d> bandColour(const ImageRgb8& image, const ImageGray8& mask, double lo,
                                          double hi) {
  int top = -1, bottom = -1;
  for (int y = 0; y < mask.height(); ++y)
    for (int x = 0; x < mask.width(); ++x)
      if (mask.at(x, y)) {
        if (top < 0) top = y;
        bottom = y;
        break;
      }
  if (top < 0) return std::nullopt;
  const int h = bottom - top + 1;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double n = 0;
  for (int y = top + static_cast<int>(lo * h); y <= std::min(bottom, top + static_cast<int>(hi * h)); ++y) {
    // The run through the row's first inside pixel (the head is the only part at these heights).
    int a = -1, b = -1;
    for (int x = 0; x < mask.width(); ++x) {
      if (mask.at(x, y)) {
        if (a < 0) a = x;
        b = x;
      } else if (a >= 0) {
        break;
      }
    }
    if (a < 0) continue;
    const int q = (b - a + 1) / 4;
    for (int x = a + q; x <= b - q; ++x) {
      for (int c = 0; c < 3; ++c)
        sum[c] += image.at(x, y, c);
      n += 1;
    }
  }
  if (n < 1) return std::nullopt;
  return Eigen::Vector3d(sum / n);
}

}  // namespace

Status checkSideOrientation(const PlaneMask& m, const std::string& viewName) {
  // The lowest row with anything, the sole band above it and the shank band (14-20 cm above the sole, above
  // any shoe).
  int bottom = -1;
  for (int r = 0; r < m.rows && bottom < 0; ++r)
    for (int c = 0; c < m.cols; ++c)
      if (m.at(c, r)) {
        bottom = r;
        break;
      }
  if (bottom < 0) return ok();
  const int cmRows = std::max(1, static_cast<int>(std::lround(0.01 / m.step)));
  double toe = -1e9, heel = 1e9, ankleSum = 0;
  int ankleCount = 0;
  for (int r = bottom; r < std::min(m.rows, bottom + 3 * cmRows); ++r)
    for (int c = 0; c < m.cols; ++c)
      if (m.at(c, r)) {
        toe = std::max(toe, m.hOf(c));
        heel = std::min(heel, m.hOf(c));
      }
  for (int r = bottom + 14 * cmRows; r < std::min(m.rows, bottom + 20 * cmRows); ++r)
    for (int c = 0; c < m.cols; ++c)
      if (m.at(c, r)) {
        ankleSum += m.hOf(c);
        ++ankleCount;
      }
  if (ankleCount == 0 || toe < heel) return ok();
  const double ankle = ankleSum / ankleCount;
  const double forward = toe - ankle, backward = ankle - heel;
  if (backward > forward + 0.04) {
    return Error(ErrorCode::kInvalidArgument,
                 "photo view '" + viewName + "' looks mirrored: the feet reach " + cm(backward) +
                     " behind the ankles and " + cm(forward) +
                     " in front (toes must point to the visitor's front): check that the left and right "
                     "photos are not swapped and the camera does not flip its image");
  }
  return ok();
}

Status checkFrontBack(const PhotoView& front, const ImageGray8& frontMask, const PhotoView& back,
                      const ImageGray8& backMask, const PhotoView& face, const ImageGray8& faceMask) {
  // Body views: the head is the top 13 % of the silhouette; its face band (eyes to mouth) 4-10 %.
  // Face view: the head fills the frame; its face band is the middle of the silhouette.
  const auto f = bandColour(front.image, frontMask, 0.04, 0.10);
  const auto b = bandColour(back.image, backMask, 0.04, 0.10);
  const auto c = bandColour(face.image, faceMask, 0.35, 0.6);
  if (!f || !b || !c) return ok();
  const double df = (*f - *c).norm(), db = (*b - *c).norm();
  if (df > 20.0 && db < 0.6 * df) {
    char buf[96];
    std::snprintf(buf, sizeof buf, " (colour distance to the face close-up: front %.0f, back %.0f)", df, db);
    return Error(ErrorCode::kInvalidArgument,
                 "photo views '" + front.name + "' and '" + back.name +
                     "' look swapped: the head in the front photo does not show the face that '" + face.name +
                     "' shows, the back photo's does (the front photo was taken from behind): check which "
                     "camera is the front one" +
                     buf);
  }
  return ok();
}

}  // namespace station::photo
