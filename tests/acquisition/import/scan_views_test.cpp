// Views of a scan: six stand-in photos framed like the booth's, the scan's outline where the camera projects
// it, its colours where it has them, plates of the backdrop alone; refusals of scans no person's size.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>

#include "acquisition/import/scan_views.h"
#include "sim/body.h"

namespace station::acquisition {
namespace {

// The built-in visitor (H-Anim frame, metres), coarse.
Mesh visitor(bool colours) {
  sim::BodyOptions o;
  o.builtinGridMetres = 0.02;
  auto b = sim::loadBody(o);
  EXPECT_TRUE(b) << b.error().toString();
  Mesh m = b ? b->mesh : Mesh{};
  if (!colours) m.colours.clear();
  return m;
}

bool differs(const ImageRgb8& a, const ImageRgb8& b, int x, int y) {
  for (int c = 0; c < 3; ++c)
    if (a.at(x, y, c) != b.at(x, y, c)) return true;
  return false;
}

TEST(ScanViews, SixViewsShowTheScanWhereTheirCamerasProjectIt) {
  const Mesh scan = visitor(false);
  ScanViewOptions o;
  o.width = 320;
  o.height = 240;
  auto views = renderScanViews(scan, o);
  ASSERT_TRUE(views) << views.error().toString();
  std::vector<std::string> names;
  for (const ScanView& v : *views)
    names.push_back(v.name);
  EXPECT_EQ(names, (std::vector<std::string>{"front", "left", "right", "back", "face_front", "face_side"}));
  for (const ScanView& v : *views) {
    SCOPED_TRACE(v.name);
    ASSERT_EQ(v.image.width(), 320);
    ASSERT_EQ(v.plate.height(), 240);
    // The scan's pixels are those that differ from the plate; they lie within the projection of its
    // vertices (one pixel of rasterisation), and every vertex the camera sees projects inside the image.
    double minU = 1e9, maxU = -1e9, minV = 1e9, maxV = -1e9;
    for (const Vec3& p : scan.positions) {
      const auto px = v.camera.project(p);
      ASSERT_TRUE(px.has_value());
      minU = std::min(minU, px->x()), maxU = std::max(maxU, px->x());
      minV = std::min(minV, px->y()), maxV = std::max(maxV, px->y());
    }
    int inside = 0, outsideProjection = 0;
    for (int y = 0; y < v.image.height(); ++y) {
      for (int x = 0; x < v.image.width(); ++x) {
        EXPECT_EQ(v.plate.at(x, y, 0), o.backdrop.x());
        if (!differs(v.image, v.plate, x, y)) continue;
        ++inside;
        const bool within = x + 1 >= minU - 1 && x <= maxU + 1 && y + 1 >= minV - 1 && y <= maxV + 1;
        if (!within) ++outsideProjection;
        // Flat shading: every scan pixel is the scan's one colour.
        EXPECT_EQ(v.image.at(x, y, 0), o.defaultColour.x());
      }
    }
    EXPECT_GT(inside, 2000);
    EXPECT_EQ(outsideProjection, 0);
    if (v.name.rfind("face", 0) == 0) continue;
    // A body view shows the whole person with a margin: the head below the top edge, the feet above the
    // bottom.
    EXPECT_GT(minV, 0.02 * o.height);
    EXPECT_LT(maxV, 0.98 * o.height);
    EXPECT_GT(minU, 0.0);
    EXPECT_LT(maxU, o.width);
  }
  // The face close-up is framed on the head: the top of the head shows, the feet do not.
  const ScanView& face = (*views)[4];
  const Vec3 top = *std::max_element(scan.positions.begin(), scan.positions.end(),
                                     [](const Vec3& a, const Vec3& b) { return a.y() < b.y(); });
  const auto topPx = face.camera.project(top);
  ASSERT_TRUE(topPx.has_value());
  EXPECT_GT(topPx->y(), 0.0);
  EXPECT_LT(topPx->y(), 0.3 * o.height);
  const auto footPx = face.camera.project(Vec3(0.1, 0.05, 0.05));
  ASSERT_TRUE(footPx.has_value());
  EXPECT_GT(footPx->y(), o.height);
}

TEST(ScanViews, TheScansColoursShow) {
  const Mesh scan = visitor(true);
  ASSERT_TRUE(scan.hasColours());
  ScanViewOptions o;
  o.width = 160;
  o.height = 120;
  o.faceViews = false;
  auto views = renderScanViews(scan, o);
  ASSERT_TRUE(views) << views.error().toString();
  ASSERT_EQ(views->size(), 4u);
  // Some scan pixel is not the default colour.
  const ScanView& front = views->front();
  int coloured = 0;
  for (int y = 0; y < front.image.height(); ++y)
    for (int x = 0; x < front.image.width(); ++x)
      if (differs(front.image, front.plate, x, y) && front.image.at(x, y, 0) != o.defaultColour.x())
        ++coloured;
  EXPECT_GT(coloured, 200);
}

// A scan coloured like the default backdrop (a blue suit) is rendered over another one: every scan pixel
// stands out of its plate by more than photo-cloning's threshold (28).
TEST(ScanViews, AScanColouredLikeTheBackdropGetsAnother) {
  Mesh scan = visitor(false);
  ScanViewOptions o;
  o.width = 160;
  o.height = 120;
  o.faceViews = false;
  scan.colours.assign(scan.positions.size(), o.backdrop);
  auto views = renderScanViews(scan, o);
  ASSERT_TRUE(views) << views.error().toString();
  const ScanView& front = views->front();
  EXPECT_NE(front.plate.at(0, 0, 0) * 65536 + front.plate.at(0, 0, 1) * 256 + front.plate.at(0, 0, 2),
            o.backdrop.x() * 65536 + o.backdrop.y() * 256 + o.backdrop.z());
  int scanPixels = 0, faint = 0;
  for (int y = 0; y < front.image.height(); ++y)
    for (int x = 0; x < front.image.width(); ++x) {
      if (front.image.at(x, y, 0) != o.backdrop.x() || front.image.at(x, y, 1) != o.backdrop.y() ||
          front.image.at(x, y, 2) != o.backdrop.z())
        continue;  // not a scan pixel (the scan is the old backdrop colour)
      ++scanPixels;
      int largest = 0;
      for (int c = 0; c < 3; ++c)
        largest = std::max(largest, std::abs(int(front.image.at(x, y, c)) - int(front.plate.at(x, y, c))));
      faint += largest <= 28 ? 1 : 0;
    }
  EXPECT_GT(scanPixels, 500);
  EXPECT_EQ(faint, 0);
}

TEST(ScanViews, RefusesScansNoPersonsSizeInMetres) {
  auto empty = renderScanViews(Mesh{});
  ASSERT_FALSE(empty);
  EXPECT_NE(empty.error().message().find("empty"), std::string::npos) << empty.error().message();
  Mesh decimetres = visitor(false);
  for (Vec3& p : decimetres.positions)
    p *= 10.0;
  auto big = renderScanViews(decimetres);
  ASSERT_FALSE(big);
  EXPECT_NE(big.error().message().find("tall"), std::string::npos) << big.error().message();
  EXPECT_NE(big.error().message().find("H-Anim frame"), std::string::npos) << big.error().message();
}

}  // namespace
}  // namespace station::acquisition
