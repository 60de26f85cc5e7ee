#include "core/image.h"

#include <gtest/gtest.h>

#include "core/fs.h"
#include "tests/support/test_data.h"

namespace station {
namespace {

TEST(Image, DepthPngIsLossless) {
  DepthImage depth(37, 21, 1);
  for (int y = 0; y < depth.height(); ++y)
    for (int x = 0; x < depth.width(); ++x)
      depth.at(x, y) = static_cast<std::uint16_t>(x * 1777 + y * 31);
  const auto dir = testing::makeTempDir("img");
  ASSERT_TRUE(writePng16(dir / "d.png", depth));
  auto back = readPng16(dir / "d.png");
  ASSERT_TRUE(back);
  EXPECT_EQ(*back, depth);
  std::filesystem::remove_all(dir);
}

TEST(Image, RgbChannelOrderSurvives) {
  ImageRgb8 rgb(4, 3, 3);
  rgb.at(1, 2, 0) = 250;  // red only
  rgb.at(3, 0, 2) = 120;  // blue only
  const auto dir = testing::makeTempDir("img");
  ASSERT_TRUE(writePng(dir / "c.png", rgb));
  auto back = readImage8(dir / "c.png");
  ASSERT_TRUE(back);
  EXPECT_EQ(back->channels(), 3);
  EXPECT_EQ(back->at(1, 2, 0), 250);
  EXPECT_EQ(back->at(1, 2, 2), 0);
  EXPECT_EQ(back->at(3, 0, 2), 120);
  std::filesystem::remove_all(dir);
}

// Halving averages 2 x 2 blocks; the channel count stays.
TEST(Image, ResizeAveragesWhenShrinking) {
  ImageRgb8 rgb(4, 2, 3);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 4; ++x)
      rgb.at(x, y, 1) = static_cast<std::uint8_t>(x < 2 ? 100 : 200 + y * 20);
  const ImageRgb8 half = resizeImage(rgb, 2, 1);
  ASSERT_EQ(half.width(), 2);
  ASSERT_EQ(half.height(), 1);
  ASSERT_EQ(half.channels(), 3);
  EXPECT_EQ(half.at(0, 0, 1), 100);
  EXPECT_EQ(half.at(1, 0, 1), 210);
  EXPECT_EQ(half.at(1, 0, 0), 0);
  EXPECT_EQ(resizeImage(rgb, 8, 4).width(), 8);
}

TEST(Image, BrokenFilesAreErrors) {
  const auto dir = testing::makeTempDir("img");
  ASSERT_TRUE(writeFileAtomic(dir / "bad.png", "\x89PNG\r\n\x1a\n garbage"));
  auto r = readImage8(dir / "bad.png");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message().find("bad.png"), std::string::npos);
  EXPECT_FALSE(readPng16(dir / "missing.png"));
  ImageRgb8 rgbFile(2, 2, 3);
  ASSERT_TRUE(writePng(dir / "rgb.png", rgbFile));
  EXPECT_FALSE(readPng16(dir / "rgb.png")) << "an 8-bit RGB PNG is not a depth image";
  EXPECT_FALSE(writePng(dir / "empty.png", ImageRgb8()));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace station
