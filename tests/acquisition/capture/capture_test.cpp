// Capture over simulated devices: every device at once, lossless frames, plates before photos, retries of
// transient faults, a dead head tolerated or fatal by the plan, all mode problems at once, cancel and skip.

#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <map>
#include <mutex>

#include "acquisition/capture/capture.h"
#include "sim/sources.h"

namespace station::acquisition {
namespace {

namespace fs = std::filesystem;

sim::SimOptions smallBooth() {
  sim::SimOptions o;
  o.body.source = sim::BodySource::kBuiltin;
  o.body.builtinGridMetres = 0.03;
  o.rig.preset = sim::RigPreset::kTowers4x2;
  o.rig.width = 80;
  o.rig.height = 60;
  o.rig.photoWidth = 160;
  o.rig.photoHeight = 120;
  o.noisePreset = "ideal";
  o.seed = 3;
  return o;
}

ConfigSchema schema() {
  ConfigSchema s = driverSchema();
  s.merge(sim::simDriverSchema()).merge(capturePlanSchema());
  return s;
}

// Two range heads and one camera, with extra YAML for the first head's block and the plan.
std::string yaml(const std::string& head0Extra = "", const std::string& plan = "") {
  return "capture:\n" + plan +
         "  devices:\n"
         "    - {id: t0_low, driver: sim, kind: range, width: 80, height: 60" +
         head0Extra +
         "}\n"
         "    - {id: t1_low, driver: sim, kind: range, width: 80, height: 60}\n"
         "    - {id: body_front, driver: sim, kind: photo, width: 160, height: 120, sim: {plate_frames: "
         "1}}\n";
}

struct Fixture {
  ConfigSchema s = schema();
  std::optional<Config> config;
  DriverRegistry registry;
  DeviceSources sources;
  fs::path raw;
  std::mutex mutex;
  std::map<std::string, std::vector<CaptureEvent>> events;

  Fixture(const std::string& text, const std::string& name) {
    auto c = Config::parse(text, "test.yaml", s);
    EXPECT_TRUE(c) << c.error().toString();
    if (!c) return;
    config.emplace(std::move(*c));
    EXPECT_TRUE(sim::registerSimDrivers(registry, sim::lazyBooth(smallBooth())));
    auto made = registry.makeAll(*config);
    EXPECT_TRUE(made) << made.error().toString();
    if (made) sources = std::move(*made);
    raw = fs::path(::testing::TempDir()) / ("capture_" + name);
    fs::remove_all(raw);
  }
  Result<CaptureOutcome> run(const std::vector<std::string>& skip = {},
                             const std::atomic<bool>* cancel = nullptr) {
    return runCapture(
        *config, sources, capturePlanFromConfig(*config), raw, skip,
        [this](const CaptureEvent& e) {
          std::lock_guard lock(mutex);
          events[e.device].push_back(e);
        },
        cancel);
  }
};

TEST(Capture, StoresEveryDeviceLosslesslyWithPlatesFirst) {
  Fixture f(yaml("", "  frames_per_head: 3\n"), "all");
  ASSERT_TRUE(f.config);
  auto outcome = f.run();
  ASSERT_TRUE(outcome) << outcome.error().toString();
  EXPECT_EQ(outcome->workingRangeHeads, 2);
  EXPECT_EQ(outcome->workingCameras, 1);
  auto stored = loadRawCapture(f.raw);
  ASSERT_TRUE(stored) << stored.error().toString();
  ASSERT_EQ(stored->size(), 3u);
  for (const RawDevice& d : *stored) {
    EXPECT_FALSE(d.failed) << d.info.id;
    if (d.info.kind == DeviceKind::kRange) {
      ASSERT_EQ(d.frames.size(), 3u) << d.info.id;
      auto depth = readRawDepth(d, d.frames[0]);
      ASSERT_TRUE(depth);
      EXPECT_EQ(depth->width(), 80);
      std::size_t returns = 0;
      for (int y = 0; y < depth->height(); ++y)
        for (int x = 0; x < depth->width(); ++x)
          returns += depth->at(x, y) != 0;
      EXPECT_GT(returns, 200u) << "the visitor should be in the depth frame of " << d.info.id;
    } else {
      ASSERT_EQ(d.frames.size(), 2u);
      EXPECT_TRUE(d.frames[0].plate);
      EXPECT_FALSE(d.frames[1].plate);
      auto plate = readRawPhoto(d, d.frames[0]);
      auto photo = readRawPhoto(d, d.frames[1]);
      ASSERT_TRUE(plate && photo);
      EXPECT_FALSE(*plate == *photo) << "the plate is the empty booth, the photo has the visitor";
    }
    EXPECT_GT(d.calibration.camera.fx, 0);
  }
  // Progress events ended with "done" for every device, counting up to the plan.
  for (const char* id : {"t0_low", "t1_low", "body_front"}) {
    ASSERT_FALSE(f.events[id].empty()) << id;
    EXPECT_EQ(f.events[id].back().message, "done");
    EXPECT_EQ(f.events[id].back().done, f.events[id].back().expected);
  }
}

TEST(Capture, TransientFaultsAreRetriedAndFramesAreKept) {
  Fixture f(yaml(", sim: {timeout_at: [1], corrupt_at: [0], disconnect_after: 2, reconnect_after_ms: 0}",
                 "  frames_per_head: 4\n  retries: 5\n  retry_backoff_ms: 1\n  timeout_ms: 100\n"),
            "retry");
  ASSERT_TRUE(f.config);
  auto outcome = f.run();
  ASSERT_TRUE(outcome) << outcome.error().toString();
  EXPECT_EQ(outcome->workingRangeHeads, 2);
  auto d = readRawDevice(f.raw / "t0_low" / "device.json");
  ASSERT_TRUE(d);
  EXPECT_FALSE(d->failed) << d->error;
  EXPECT_EQ(d->frames.size(), 4u);
  EXPECT_GE(d->retries, 3);  // corrupt, timeout, disconnect
  bool warned = false;
  for (const std::string& w : outcome->warnings)
    warned |= w.find("t0_low: recovered") != std::string::npos;
  EXPECT_TRUE(warned);
}

TEST(Capture, DeadHeadIsToleratedOrFatalAsThePlanSays) {
  {
    Fixture f(
        yaml(", sim: {disconnect_after: 1}", "  frames_per_head: 2\n  retries: 2\n  retry_backoff_ms: 1\n"),
        "dead_ok");
    ASSERT_TRUE(f.config);
    auto outcome = f.run();
    ASSERT_TRUE(outcome) << outcome.error().toString();
    EXPECT_EQ(outcome->workingRangeHeads, 1);
    auto d = readRawDevice(f.raw / "t0_low" / "device.json");
    ASSERT_TRUE(d);
    EXPECT_TRUE(d->failed);
    EXPECT_EQ(d->frames.size(), 1u) << "the frame read before the disconnect is kept";
    EXPECT_TRUE(fs::exists(f.raw / "t0_low" / "frame_0000.png"));
    // The warnings say it failed (with its retries), never that it recovered.
    bool failed = false, recovered = false;
    for (const std::string& w : outcome->warnings) {
      failed |= w.find("range head failed: t0_low after ") != std::string::npos;
      recovered |= w.find("t0_low: recovered") != std::string::npos;
    }
    EXPECT_TRUE(failed);
    EXPECT_FALSE(recovered);
  }
  Fixture f(yaml(", sim: {disconnect_after: 1}",
                 "  frames_per_head: 2\n  retries: 1\n  retry_backoff_ms: 1\n  min_range_heads: 2\n"),
            "dead_fatal");
  ASSERT_TRUE(f.config);
  auto outcome = f.run();
  ASSERT_FALSE(outcome);
  EXPECT_NE(outcome.error().message().find("t0_low"), std::string::npos) << outcome.error().message();
  EXPECT_NE(outcome.error().message().find("min_range_heads"), std::string::npos);
  EXPECT_TRUE(fs::exists(f.raw / "t1_low" / "device.json")) << "working devices are stored anyway";
}

TEST(Capture, SkippedDevicesAreNotCapturedAgainAndCancelKeepsWhatIsStored) {
  Fixture f(yaml(), "skip");
  ASSERT_TRUE(f.config);
  auto first = f.run();
  ASSERT_TRUE(first);
  const auto stamp = fs::last_write_time(f.raw / "t0_low" / "device.json");
  fs::remove_all(f.raw / "t1_low");
  auto second = f.run({"t0_low", "body_front"});
  ASSERT_TRUE(second) << second.error().toString();
  EXPECT_EQ(fs::last_write_time(f.raw / "t0_low" / "device.json"), stamp);
  EXPECT_TRUE(fs::exists(f.raw / "t1_low" / "device.json"));
  EXPECT_EQ(second->devices.size(), 3u);

  Fixture g(yaml(", sim: {slow_ms: 30}", "  frames_per_head: 50\n"), "cancel");
  ASSERT_TRUE(g.config);
  std::atomic<bool> cancel{true};
  auto cancelled = g.run({}, &cancel);
  ASSERT_FALSE(cancelled);
  EXPECT_EQ(cancelled.error().code(), ErrorCode::kCancelled);
}

TEST(Capture, EveryModeProblemIsReportedAtOnce) {
  Fixture f(yaml(", minRangeM: 2.0, maxRangeM: 1.0", "  min_range_heads: 3\n"), "modes");
  ASSERT_TRUE(f.config);
  auto outcome = f.run();
  ASSERT_FALSE(outcome);
  EXPECT_NE(outcome.error().message().find("t0_low"), std::string::npos) << outcome.error().message();
}

}  // namespace
}  // namespace station::acquisition
