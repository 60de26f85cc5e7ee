// The raw store: device records and calibrations round-trip, frames are lossless, broken records are
// clear errors, unfinished device folders are not taken for finished ones.

#include <gtest/gtest.h>

#include <filesystem>

#include "acquisition/store/raw_store.h"
#include "core/fs.h"

namespace station::acquisition {
namespace {

namespace fs = std::filesystem;

Calibration someCalibration() {
  Calibration c;
  c.camera = CameraModel::fromFov(64, 48, 58);
  c.camera.k1 = 0.01;
  c.camera.p2 = -0.002;
  c.camera.lookAt({1.0, 1.2, 1.5}, {0, 0.9, 0});
  c.depthScaleMetres = 0.0005;
  return c;
}

TEST(RawStore, DeviceRecordAndFramesRoundTrip) {
  const fs::path raw = fs::path(::testing::TempDir()) / "raw_roundtrip";
  fs::remove_all(raw);
  RawDevice d;
  d.info.id = "t0_low";
  d.info.driver = "sim";
  d.info.kind = DeviceKind::kRange;
  d.calibration = someCalibration();
  d.retries = 2;
  d.warnings = {"dropped corrupt frame 3"};
  DepthImage depth(64, 48, 1);
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x)
      depth.at(x, y) = static_cast<std::uint16_t>(x * 1000 + y * 7);
  ASSERT_TRUE(writePng16(raw / "t0_low" / "frame_0000.png", depth));
  d.frames.push_back({"frame_0000.png", 5, 100, 200, FrameStatus::kOk, false});
  ASSERT_TRUE(writeRawDevice(raw, d));
  // An unfinished device (frames but no device.json) is not listed.
  ASSERT_TRUE(writePng16(raw / "t1_low" / "frame_0000.png", depth));

  auto all = loadRawCapture(raw);
  ASSERT_TRUE(all) << all.error().toString();
  ASSERT_EQ(all->size(), 1u);
  const RawDevice& back = (*all)[0];
  EXPECT_EQ(back.info.id, "t0_low");
  EXPECT_EQ(back.retries, 2);
  EXPECT_EQ(back.warnings, d.warnings);
  EXPECT_TRUE(back.calibration == d.calibration);
  ASSERT_EQ(back.frames.size(), 1u);
  EXPECT_EQ(back.frames[0].sequence, 5u);
  EXPECT_EQ(back.firstPlate(), nullptr);
  ASSERT_NE(back.lastShot(), nullptr);
  EXPECT_EQ(back.lastShot()->file, "frame_0000.png");
  RawDevice camera;
  camera.frames = {{"plate_0000.png", 0, 0, 0, FrameStatus::kOk, true},
                   {"plate_0001.png", 1, 0, 0, FrameStatus::kOk, true},
                   {"frame_0000.png", 2, 0, 0, FrameStatus::kOk, false},
                   {"frame_0001.png", 3, 0, 0, FrameStatus::kOk, false}};
  EXPECT_EQ(camera.firstPlate()->file, "plate_0000.png");
  EXPECT_EQ(camera.lastShot()->file, "frame_0001.png");
  auto pixels = readRawDepth(back, back.frames[0]);
  ASSERT_TRUE(pixels);
  EXPECT_TRUE(*pixels == depth);
}

TEST(RawStore, BrokenRecordsAreClearErrors) {
  const fs::path raw = fs::path(::testing::TempDir()) / "raw_broken";
  fs::remove_all(raw);
  ASSERT_TRUE(writeFileAtomic(raw / "cam" / "device.json", "{\"id\": \"cam\", \"kind\": "));
  auto all = loadRawCapture(raw);
  ASSERT_FALSE(all);
  EXPECT_NE(all.error().message().find("cam/device.json"), std::string::npos);
  EXPECT_NE(all.error().message().find("station resume"), std::string::npos);
  // A frame name that escapes the device folder is refused.
  ASSERT_TRUE(
      writeFileAtomic(raw / "cam" / "device.json",
                      R"({"id":"cam","kind":"photo","frames":[{"file":"../../etc/passwd","sequence":0,)"
                      R"("sensor_time_ns":0,"host_time_ns":0}]})"));
  auto escaped = loadRawCapture(raw);
  ASSERT_FALSE(escaped);
  EXPECT_NE(escaped.error().message().find("plain file name"), std::string::npos);
  EXPECT_FALSE(loadRawCapture(raw / "missing"));
  EXPECT_FALSE(calibrationFromJson("{}", "calibration.json"));
  auto c = calibrationFromJson(calibrationToJson(someCalibration()), "calibration.json");
  ASSERT_TRUE(c);
  EXPECT_TRUE(*c == someCalibration());
}

}  // namespace
}  // namespace station::acquisition
