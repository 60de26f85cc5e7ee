// DriverRegistry: explicit registration, building devices from config blocks, errors naming config keys.
#include <gtest/gtest.h>

#include "drivers/api/registry.h"
#include "drivers/record/replay_source.h"
#include "tests/drivers/fixtures.h"
#include "tests/support/test_data.h"

namespace station {
namespace {

ConfigSchema schema() {
  ConfigSchema s = driverSchema();
  s.merge(replaySchema());
  return s;
}

class RegistryTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(addReplayDrivers(registry_));
    const RangeMode mode = testing::smallRangeMode();
    rangeFile_ = dir_ / "head.srec";
    ASSERT_TRUE(testing::writeRecording(rangeFile_, testing::testInfo("recorded_head", DeviceKind::kRange),
                                        mode, {testing::makeRangeFrames("recorded_head", mode, 2)}));
    const PhotoMode photo = testing::smallPhotoMode();
    photoFile_ = dir_ / "cam.srec";
    ASSERT_TRUE(testing::writeRecording(photoFile_, testing::testInfo("recorded_cam", DeviceKind::kPhoto),
                                        photo, {testing::makePhotoFrames("recorded_cam", photo, 2)}));
  }

  Result<Config> parse(const std::string& yaml) { return Config::parse(yaml, "booth.yaml", schema_); }

  ConfigSchema schema_ = schema();
  DriverRegistry registry_;
  std::filesystem::path dir_ = testing::makeTempDir("registry_test");
  std::filesystem::path rangeFile_;
  std::filesystem::path photoFile_;
};

TEST_F(RegistryTest, BuildsEveryDeviceOfTheConfigByKind) {
  auto config = parse(
      "capture:\n  devices:\n"
      "    - {id: front, driver: replay, kind: range, replay: {file: " +
      rangeFile_.string() +
      "}}\n"
      "    - {id: left_cam, driver: replay, kind: photo, replay: {file: " +
      photoFile_.string() + ", realTime: true}}\n");
  ASSERT_TRUE(config) << config.error().toString();
  auto sources = registry_.makeAll(*config);
  ASSERT_TRUE(sources) << sources.error().toString();
  ASSERT_EQ(sources->ranges.size(), 1u);
  ASSERT_EQ(sources->photos.size(), 1u);
  // The config id replaces the recorded one, in info() and in frames.
  EXPECT_EQ(sources->ranges[0]->info().id, "front");
  EXPECT_EQ(sources->ranges[0]->info().serial, "SN0042");
  EXPECT_EQ(sources->photos[0]->info().id, "left_cam");
  RangeSource& head = *sources->ranges[0];
  ASSERT_TRUE(head.configure(testing::smallRangeMode()));
  ASSERT_TRUE(head.start());
  auto frame = head.read(1000);
  ASSERT_TRUE(frame) << frame.error().toString();
  EXPECT_EQ(frame->deviceId, "front");
}

TEST_F(RegistryTest, ModeComesFromTheDeviceBlock) {
  auto config = parse(
      "capture:\n  devices:\n    - {id: a, driver: replay, kind: range, width: 320, height: 240, "
      "fps: 15, minRangeM: 0.5, maxRangeM: 3}\n    - {id: b, driver: replay, kind: photo}\n");
  ASSERT_TRUE(config) << config.error().toString();
  const RangeMode range = rangeModeFromConfig(config->item("capture.devices", 0));
  EXPECT_EQ(range, (RangeMode{320, 240, 15.0, 0.5, 3.0}));
  const PhotoMode photo = photoModeFromConfig(config->item("capture.devices", 1));
  EXPECT_EQ(photo, (PhotoMode{640, 480})) << "defaults of the width/height keys";
}

TEST_F(RegistryTest, UnknownDriverSuggestsTheNearestNameAndNamesTheKey) {
  auto config = parse("capture:\n  devices:\n    - {id: a, driver: replya, kind: range}\n");
  ASSERT_TRUE(config) << config.error().toString();
  auto source = registry_.makeRange(config->item("capture.devices", 0), "capture.devices[0]");
  ASSERT_FALSE(source);
  EXPECT_EQ(source.error().code(), ErrorCode::kNotFound);
  const std::string& m = source.error().message();
  EXPECT_NE(m.find("capture.devices[0].driver"), std::string::npos) << m;
  EXPECT_NE(m.find("did you mean 'replay'?"), std::string::npos) << m;
  EXPECT_NE(m.find("known: replay"), std::string::npos) << m;
}

TEST_F(RegistryTest, DriverOfTheOtherKindIsPointedOut) {
  DriverRegistry registry;
  ASSERT_TRUE(registry.addPhoto("webcam", [](const Config&) -> Result<std::unique_ptr<PhotoSource>> {
    return Error(ErrorCode::kUnsupported, "not built");
  }));
  auto config = parse("capture:\n  devices:\n    - {id: a, driver: webcam, kind: range}\n");
  ASSERT_TRUE(config);
  auto source = registry.makeRange(config->item("capture.devices", 0), "capture.devices[0]");
  ASSERT_FALSE(source);
  EXPECT_NE(source.error().message().find("check capture.devices[0].kind"), std::string::npos)
      << source.error().message();
}

TEST_F(RegistryTest, FactoryErrorsCarryTheDeviceBlock) {
  auto config = parse(
      "capture:\n  devices:\n    - {id: a, driver: replay, kind: range, replay: {file: "
      "/nonexistent/x.srec}}\n");
  ASSERT_TRUE(config);
  auto source = registry_.makeRange(config->item("capture.devices", 0), "capture.devices[0]");
  ASSERT_FALSE(source);
  EXPECT_NE(source.error().message().find("capture.devices[0] (a, driver replay)"), std::string::npos)
      << source.error().message();
  EXPECT_NE(source.error().message().find("/nonexistent/x.srec"), std::string::npos)
      << source.error().message();
}

TEST_F(RegistryTest, EveryProblemIsReportedAtOnce) {
  auto config = parse(
      "capture:\n  devices:\n"
      "    - {id: a, driver: sim, kind: range}\n"
      "    - {id: a, driver: replay, kind: photo, replay: {file: " +
      photoFile_.string() +
      "}}\n"
      "    - {id: c, driver: replay, kind: range}\n"
      "    - {id: d, driver: replay, kind: range, replay: {file: " +
      photoFile_.string() + "}}\n");
  ASSERT_TRUE(config) << config.error().toString();
  auto sources = registry_.makeAll(*config);
  ASSERT_FALSE(sources);
  const std::string& m = sources.error().message();
  EXPECT_NE(m.find("capture.devices[0].driver: unknown range driver 'sim'"), std::string::npos) << m;
  EXPECT_NE(m.find("capture.devices[1].id: 'a' is used by an earlier device"), std::string::npos) << m;
  EXPECT_NE(m.find("capture.devices[2] (c, driver replay): replay.file is empty"), std::string::npos) << m;
  EXPECT_NE(m.find("capture.devices[3] (d, driver replay)"), std::string::npos) << m;
  EXPECT_NE(m.find("records a photo device"), std::string::npos) << m;
}

TEST_F(RegistryTest, RegistrationMistakesAreErrors) {
  DriverRegistry registry;
  ASSERT_TRUE(addReplayDrivers(registry));
  Status twice = addReplayDrivers(registry);
  ASSERT_FALSE(twice);
  EXPECT_NE(twice.error().message().find("'replay' is already registered"), std::string::npos);
  Status unnamed = registry.addRange("", [](const Config&) -> Result<std::unique_ptr<RangeSource>> {
    return Error(ErrorCode::kInternal, "unused");
  });
  EXPECT_FALSE(unnamed);
  EXPECT_FALSE(registry.addPhoto("empty", PhotoFactory{}));
  EXPECT_EQ(registry.rangeDrivers(), std::vector<std::string>{"replay"});
  EXPECT_EQ(registry.photoDrivers(), std::vector<std::string>{"replay"});
}

TEST_F(RegistryTest, FactoryBuildingTheWrongIdIsRefused) {
  DriverRegistry registry;
  const auto file = rangeFile_;
  ASSERT_TRUE(registry.addRange("stubborn", [file](const Config&) -> Result<std::unique_ptr<RangeSource>> {
    STATION_ASSIGN_OR_RETURN(auto source, ReplayRangeSource::open(file));  // keeps the recorded id
    return std::unique_ptr<RangeSource>(std::move(source));
  }));
  auto config = parse("capture:\n  devices:\n    - {id: front, driver: stubborn, kind: range}\n");
  ASSERT_TRUE(config);
  auto source = registry.makeRange(config->item("capture.devices", 0), "capture.devices[0]");
  ASSERT_FALSE(source);
  EXPECT_NE(source.error().message().find("built device 'recorded_head' instead of 'front'"),
            std::string::npos)
      << source.error().message();
}

TEST_F(RegistryTest, SchemaRequiresIdDriverAndKind) {
  auto config = parse("capture:\n  devices:\n    - {width: 10}\n");
  ASSERT_FALSE(config);
  const std::string& m = config.error().message();
  EXPECT_NE(m.find("capture.devices[0].id"), std::string::npos) << m;
  EXPECT_NE(m.find("capture.devices[0].driver"), std::string::npos) << m;
  EXPECT_NE(m.find("capture.devices[0].kind"), std::string::npos) << m;
  auto badKind = parse("capture:\n  devices:\n    - {id: a, driver: x, kind: lidar}\n");
  ASSERT_FALSE(badKind);
  EXPECT_NE(badKind.error().message().find("lidar"), std::string::npos) << badKind.error().message();
}

}  // namespace
}  // namespace station
