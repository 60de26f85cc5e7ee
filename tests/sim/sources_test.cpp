// The sim driver: contract suite on SimRangeSource / SimPhotoSource, faults, the registry and its errors.
#include <gtest/gtest.h>

#include <thread>

#include "drivers/api/registry.h"
#include "sim/sources.h"
#include "tests/drivers/contract/contract.h"
#include "tests/sim/fixtures.h"

namespace station::sim {
namespace {

using contract::ContractScenario;
using contract::ScenarioKind;

FaultOptions faultsFor(const ContractScenario& scenario) {
  FaultOptions f;
  switch (scenario.kind) {
    case ScenarioKind::kNormal:
      break;
    case ScenarioKind::kTimeout:
      f.timeoutAt = {static_cast<std::uint64_t>(scenario.frames)};
      break;
    case ScenarioKind::kDisconnectAfterN:
      f.disconnectAfter = scenario.frames;
      break;
    case ScenarioKind::kEndOfStreamAfterN:
      f.endAfter = scenario.frames;
      break;
  }
  return f;
}

DeviceInfo infoFor(const std::string& id, DeviceKind kind) {
  DeviceInfo i;
  i.id = id;
  i.driver = "sim";
  i.kind = kind;
  return i;
}

contract::RangeContractAdapter simRangeAdapter() {
  contract::RangeContractAdapter a;
  a.name = "SimRange";
  a.supported = {ScenarioKind::kNormal, ScenarioKind::kTimeout, ScenarioKind::kDisconnectAfterN,
                 ScenarioKind::kEndOfStreamAfterN};
  a.mode.width = 160;
  a.mode.height = 120;
  a.mode.fps = 30;
  a.mode.minRangeM = 0.4;
  a.mode.maxRangeM = 3.0;
  RangeMode other = a.mode;
  other.width = 200;
  a.unsupportedMode = other;
  a.makeSource = [](const ContractScenario& s) -> Result<std::unique_ptr<RangeSource>> {
    auto booth = testing::smallBooth();
    if (!booth) return Error(ErrorCode::kInternal, "no booth");
    return std::unique_ptr<RangeSource>(
        new SimRangeSource(infoFor("t0_low", DeviceKind::kRange), booth, 0, faultsFor(s)));
  };
  return a;
}

contract::PhotoContractAdapter simPhotoAdapter() {
  contract::PhotoContractAdapter a;
  a.name = "SimPhoto";
  a.supported = {ScenarioKind::kNormal, ScenarioKind::kTimeout, ScenarioKind::kDisconnectAfterN,
                 ScenarioKind::kEndOfStreamAfterN};
  a.mode.width = 160;
  a.mode.height = 120;
  PhotoMode other = a.mode;
  other.height = 90;
  a.unsupportedMode = other;
  a.makeSource = [](const ContractScenario& s) -> Result<std::unique_ptr<PhotoSource>> {
    auto booth = testing::smallBooth();
    if (!booth) return Error(ErrorCode::kInternal, "no booth");
    return std::unique_ptr<PhotoSource>(
        new SimPhotoSource(infoFor("body_front", DeviceKind::kPhoto), booth, 0, faultsFor(s)));
  };
  return a;
}

}  // namespace
}  // namespace station::sim

namespace station::contract {
INSTANTIATE_TEST_SUITE_P(Sim, RangeContractTest, ::testing::Values(station::sim::simRangeAdapter()),
                         AdapterName());
INSTANTIATE_TEST_SUITE_P(Sim, PhotoContractTest, ::testing::Values(station::sim::simPhotoAdapter()),
                         AdapterName());
}  // namespace station::contract

namespace station::sim {
namespace {

RangeMode smallMode() {
  RangeMode m;
  m.width = 160;
  m.height = 120;
  m.minRangeM = 0.4;
  m.maxRangeM = 3.0;
  return m;
}

TEST(FaultInjector, ScriptsTimeoutsCorruptionDisconnectAndReconnect) {
  FaultOptions o;
  o.timeoutAt = {1};
  o.corruptAt = {2};
  o.disconnectAfter = 4;
  o.reconnectAfterMs = 100;
  FaultInjector f(o);
  EXPECT_EQ(f.nextRead(100, 0), FaultAction::kDeliver);         // frame 0
  EXPECT_EQ(f.nextRead(100, 0), FaultAction::kTimeout);         // read 1
  EXPECT_EQ(f.nextRead(100, 0), FaultAction::kDeliver);         // frame 1
  EXPECT_EQ(f.nextRead(100, 0), FaultAction::kDeliverCorrupt);  // frame 2
  EXPECT_EQ(f.nextRead(100, 0), FaultAction::kDeliver);         // frame 3
  EXPECT_EQ(f.nextRead(100, 1000), FaultAction::kDisconnect);
  EXPECT_FALSE(f.available(1050));
  EXPECT_TRUE(f.available(1100));
  f.restart();
  EXPECT_EQ(f.nextRead(100, 1100), FaultAction::kDeliver);
  for (int i = 0; i < 10; ++i)
    EXPECT_NE(f.nextRead(100, 1100), FaultAction::kDisconnect);  // reconnected: stays
}

TEST(FaultInjector, SlowDeviceTimesOutShortReads) {
  FaultOptions o;
  o.slowMs = 50;
  FaultInjector f(o);
  EXPECT_EQ(f.nextRead(10, 0), FaultAction::kTimeout);
  EXPECT_EQ(f.nextRead(100, 0), FaultAction::kDeliver);
}

TEST(SimRangeSource, FramesAreTheBoothsFramesAndCorruptIsFlagged) {
  auto booth = testing::smallBooth();
  ASSERT_TRUE(booth);
  FaultOptions o;
  o.corruptAt = {1};
  SimRangeSource source(infoFor("t0_low", DeviceKind::kRange), booth, 0, o);
  ASSERT_TRUE(source.configure(smallMode()));
  ASSERT_TRUE(source.start());
  auto f0 = source.read(1000);
  auto f1 = source.read(1000);
  ASSERT_TRUE(f0 && f1);
  EXPECT_EQ(f0->status, FrameStatus::kOk);
  EXPECT_EQ(f0->depth, booth->rangeFrame(0, 0)->depth);
  EXPECT_EQ(f1->status, FrameStatus::kCorrupt);
  EXPECT_NE(f1->depth, booth->rangeFrame(0, 1)->depth);
}

TEST(SimRangeSource, ReconnectsAfterTheDelay) {
  auto booth = testing::smallBooth();
  ASSERT_TRUE(booth);
  FaultOptions o;
  o.disconnectAfter = 1;
  o.reconnectAfterMs = 150;
  SimRangeSource source(infoFor("t0_low", DeviceKind::kRange), booth, 0, o);
  ASSERT_TRUE(source.configure(smallMode()));
  ASSERT_TRUE(source.start());
  ASSERT_TRUE(source.read(1000));
  auto gone = source.read(1000);
  ASSERT_FALSE(gone);
  EXPECT_EQ(gone.error().code(), ErrorCode::kDisconnected);
  EXPECT_EQ(source.state(), SourceState::kFailed);
  ASSERT_TRUE(source.stop());
  auto early = source.configure(smallMode());
  ASSERT_FALSE(early);
  EXPECT_EQ(early.error().code(), ErrorCode::kDisconnected);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  ASSERT_TRUE(source.configure(smallMode()));
  ASSERT_TRUE(source.start());
  EXPECT_TRUE(source.read(1000));
}

TEST(SimDriver, RegistryBuildsDevicesByRigName) {
  DriverRegistry registry;
  auto booth = testing::smallBooth();
  ASSERT_TRUE(booth);
  ASSERT_TRUE(
      registerSimDrivers(registry, [booth]() -> Result<std::shared_ptr<const SimBooth>> { return booth; }));
  ConfigSchema schema = driverSchema();
  schema.merge(simDriverSchema());
  const std::string yaml = R"(
capture:
  devices:
    - {id: t0_low, driver: sim, kind: range, width: 160, height: 120}
    - {id: cam, driver: sim, kind: photo, width: 160, height: 120, sim: {head: body_front, corrupt_at: [0]}}
)";
  auto config = Config::parse(yaml, "devices.yaml", schema);
  ASSERT_TRUE(config) << config.error().toString();
  auto all = registry.makeAll(*config);
  ASSERT_TRUE(all) << all.error().toString();
  ASSERT_EQ(all->ranges.size(), 1u);
  ASSERT_EQ(all->photos.size(), 1u);
  PhotoSource& cam = *all->photos[0];
  PhotoMode mode;
  mode.width = 160;
  mode.height = 120;
  ASSERT_TRUE(cam.configure(mode));
  ASSERT_TRUE(cam.start());
  auto frame = cam.read(1000);
  ASSERT_TRUE(frame);
  EXPECT_EQ(frame->status, FrameStatus::kCorrupt);
}

TEST(SimDriver, UnknownHeadIsNamed) {
  DriverRegistry registry;
  auto booth = testing::smallBooth();
  ASSERT_TRUE(booth);
  ASSERT_TRUE(
      registerSimDrivers(registry, [booth]() -> Result<std::shared_ptr<const SimBooth>> { return booth; }));
  ConfigSchema schema = driverSchema();
  schema.merge(simDriverSchema());
  auto config = Config::parse("capture:\n  devices:\n    - {id: nowhere, driver: sim, kind: range}\n",
                              "d.yaml", schema);
  ASSERT_TRUE(config);
  auto all = registry.makeAll(*config);
  ASSERT_FALSE(all);
  EXPECT_NE(all.error().message().find("nowhere"), std::string::npos) << all.error().message();
}

}  // namespace
}  // namespace station::sim

namespace station::sim {
namespace {

TEST(SimDriver, LazyBoothReportsItsErrorEveryTime) {
  SimOptions o;
  o.body.source = BodySource::kFile;
  o.body.path = "/nonexistent/visitor.ply";
  SimBoothProvider provider = lazyBooth(o);
  auto first = provider();
  auto second = provider();
  ASSERT_FALSE(first);
  ASSERT_FALSE(second);
  EXPECT_NE(first.error().message().find("visitor.ply"), std::string::npos) << first.error().message();
  EXPECT_EQ(first.error().message(), second.error().message());
}

}  // namespace
}  // namespace station::sim
