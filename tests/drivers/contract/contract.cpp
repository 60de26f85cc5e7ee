// The contract suites. Each check is a template over the source kind, run by one TEST_P per kind.
#include "tests/drivers/contract/contract.h"

#include <algorithm>
#include <chrono>

namespace station::contract {

const char* scenarioName(ScenarioKind kind) {
  switch (kind) {
    case ScenarioKind::kNormal:
      return "normal";
    case ScenarioKind::kTimeout:
      return "timeout";
    case ScenarioKind::kDisconnectAfterN:
      return "disconnect-after-n";
    case ScenarioKind::kEndOfStreamAfterN:
      return "end-of-stream-after-n";
  }
  return "unknown";
}

template <class SourceT>
bool ContractAdapter<SourceT>::supports(ScenarioKind kind) const {
  return std::find(supported.begin(), supported.end(), kind) != supported.end();
}

template struct ContractAdapter<RangeSource>;
template struct ContractAdapter<PhotoSource>;

namespace {

struct Size {
  int width;
  int height;
  int channels;
};
Size sizeOf(const RangeFrame& f) {
  return {f.depth.width(), f.depth.height(), f.depth.channels()};
}
Size sizeOf(const PhotoFrame& f) {
  return {f.rgb.width(), f.rgb.height(), f.rgb.channels()};
}
constexpr int channelsOf(const RangeMode&) {
  return 1;
}
constexpr int channelsOf(const PhotoMode&) {
  return 3;
}
constexpr DeviceKind kindOf(const RangeMode&) {
  return DeviceKind::kRange;
}
constexpr DeviceKind kindOf(const PhotoMode&) {
  return DeviceKind::kPhoto;
}

std::string describe(const Error& error) {
  return std::string(errorCodeName(error.code())) + ": " + error.toString();
}

// Builds a source; a factory error fails the test (the returned pointer is then null).
template <class SourceT>
std::unique_ptr<SourceT> make(const ContractAdapter<SourceT>& adapter, ContractScenario scenario) {
  auto source = adapter.makeSource(scenario);
  if (!source) {
    ADD_FAILURE() << adapter.name << ": makeSource(" << scenarioName(scenario.kind)
                  << ") failed: " << describe(source.error());
    return nullptr;
  }
  if (!*source) ADD_FAILURE() << adapter.name << ": makeSource returned a null source";
  return std::move(*source);
}

#define CONTRACT_REQUIRE(adapter, kind) \
  if (!(adapter).supports(kind))        \
  GTEST_SKIP() << (adapter).name << " cannot produce the '" << scenarioName(kind) << "' scenario"

template <class SourceT>
void configureAndStart(SourceT& source, const typename SourceT::Mode& mode) {
  auto calibration = source.configure(mode);
  ASSERT_TRUE(calibration) << describe(calibration.error());
  ASSERT_EQ(source.state(), SourceState::kConfigured);
  Status started = source.start();
  ASSERT_TRUE(started) << describe(started.error());
  ASSERT_EQ(source.state(), SourceState::kRunning);
}

// Reads one frame that must arrive intact, in the configured size.
template <class SourceT>
void readIntact(SourceT& source, typename SourceT::Frame& out) {
  auto frame = source.read(kReadTimeoutMs);
  ASSERT_TRUE(frame) << describe(frame.error());
  EXPECT_EQ(frame->deviceId, source.info().id);
  EXPECT_EQ(frame->status, FrameStatus::kOk) << frameStatusName(frame->status);
  ASSERT_TRUE(source.mode());
  const Size size = sizeOf(*frame);
  EXPECT_EQ(size.width, source.mode()->width);
  EXPECT_EQ(size.height, source.mode()->height);
  EXPECT_EQ(size.channels, channelsOf(*source.mode()));
  out = std::move(*frame);
}

template <class SourceT>
void describesItself(const ContractAdapter<SourceT>& adapter) {
  CONTRACT_REQUIRE(adapter, ScenarioKind::kNormal);
  auto source = make(adapter, {ScenarioKind::kNormal, 1});
  ASSERT_TRUE(source);
  EXPECT_FALSE(source->info().id.empty());
  EXPECT_FALSE(source->info().driver.empty());
  EXPECT_EQ(source->info().kind, kindOf(adapter.mode));
  EXPECT_EQ(source->state(), SourceState::kIdle);
  EXPECT_FALSE(source->mode());
  EXPECT_FALSE(source->calibration());
  auto mode = adapter.mode;
  const ModeCheck check = source->validate(mode);
  EXPECT_EQ(check.verdict, ModeVerdict::kValid) << check.reason;
  EXPECT_EQ(mode, adapter.mode);
  EXPECT_EQ(source->state(), SourceState::kIdle) << "validate() must not change the state";
}

template <class SourceT>
void configureGivesCalibration(const ContractAdapter<SourceT>& adapter) {
  CONTRACT_REQUIRE(adapter, ScenarioKind::kNormal);
  auto source = make(adapter, {ScenarioKind::kNormal, 1});
  ASSERT_TRUE(source);
  auto calibration = source->configure(adapter.mode);
  ASSERT_TRUE(calibration) << describe(calibration.error());
  EXPECT_EQ(calibration->camera.width, adapter.mode.width);
  EXPECT_EQ(calibration->camera.height, adapter.mode.height);
  EXPECT_TRUE(calibration->camera.validate()) << calibration->camera.validate().error().toString();
  EXPECT_GT(calibration->depthScaleMetres, 0.0);
  EXPECT_TRUE(calibration->worldFromSensor().matrix().allFinite());
  ASSERT_TRUE(source->mode());
  EXPECT_EQ(*source->mode(), adapter.mode);
  ASSERT_TRUE(source->calibration());
  EXPECT_EQ(*source->calibration(), *calibration);
}

template <class SourceT>
void startStopCycles(const ContractAdapter<SourceT>& adapter) {
  CONTRACT_REQUIRE(adapter, ScenarioKind::kNormal);
  constexpr int kCycles = 3;
  constexpr int kFramesPerCycle = 2;
  auto source = make(adapter, {ScenarioKind::kNormal, kCycles * kFramesPerCycle});
  ASSERT_TRUE(source);
  auto calibration = source->configure(adapter.mode);
  ASSERT_TRUE(calibration) << describe(calibration.error());
  for (int cycle = 0; cycle < kCycles; ++cycle) {
    SCOPED_TRACE("cycle " + std::to_string(cycle));
    Status started = source->start();
    ASSERT_TRUE(started) << describe(started.error());
    EXPECT_EQ(source->state(), SourceState::kRunning);
    for (int i = 0; i < kFramesPerCycle; ++i) {
      typename SourceT::Frame frame;
      ASSERT_NO_FATAL_FAILURE(readIntact(*source, frame));
    }
    EXPECT_TRUE(source->stop());
    EXPECT_EQ(source->state(), SourceState::kStopped);
  }
}

template <class SourceT>
void unbalancedStop(const ContractAdapter<SourceT>& adapter) {
  CONTRACT_REQUIRE(adapter, ScenarioKind::kNormal);
  auto source = make(adapter, {ScenarioKind::kNormal, 1});
  ASSERT_TRUE(source);
  EXPECT_TRUE(source->stop()) << "stop() before anything must be harmless";
  EXPECT_EQ(source->state(), SourceState::kIdle);
  ASSERT_TRUE(source->configure(adapter.mode));
  EXPECT_TRUE(source->stop()) << "stop() without start() must be harmless";
  EXPECT_EQ(source->state(), SourceState::kConfigured);
  ASSERT_TRUE(source->start());
  EXPECT_TRUE(source->stop());
  EXPECT_TRUE(source->stop()) << "stop() must be idempotent";
  EXPECT_EQ(source->state(), SourceState::kStopped);
}

template <class SourceT>
void wrongStateCalls(const ContractAdapter<SourceT>& adapter) {
  CONTRACT_REQUIRE(adapter, ScenarioKind::kNormal);
  auto source = make(adapter, {ScenarioKind::kNormal, 1});
  ASSERT_TRUE(source);
  auto early = source->read(10);
  ASSERT_FALSE(early) << "read() before configure() delivered a frame";
  EXPECT_EQ(early.error().code(), ErrorCode::kFailedPrecondition) << describe(early.error());
  Status startEarly = source->start();
  ASSERT_FALSE(startEarly);
  EXPECT_EQ(startEarly.error().code(), ErrorCode::kFailedPrecondition);

  ASSERT_TRUE(source->configure(adapter.mode));
  auto beforeStart = source->read(10);
  ASSERT_FALSE(beforeStart) << "read() before start() delivered a frame";
  EXPECT_EQ(beforeStart.error().code(), ErrorCode::kFailedPrecondition);

  ASSERT_TRUE(source->start());
  Status again = source->start();
  ASSERT_FALSE(again);
  EXPECT_EQ(again.error().code(), ErrorCode::kFailedPrecondition);
  auto reconfigure = source->configure(adapter.mode);
  ASSERT_FALSE(reconfigure);
  EXPECT_EQ(reconfigure.error().code(), ErrorCode::kFailedPrecondition);
  auto negative = source->read(-1);
  ASSERT_FALSE(negative);
  EXPECT_EQ(negative.error().code(), ErrorCode::kInvalidArgument);
  EXPECT_EQ(source->state(), SourceState::kRunning) << "misuse must not change the state";

  ASSERT_TRUE(source->stop());
  auto afterStop = source->read(10);
  ASSERT_FALSE(afterStop) << "read() after stop() delivered a frame";
  EXPECT_EQ(afterStop.error().code(), ErrorCode::kFailedPrecondition);
}

template <class SourceT>
void unsupportedModeIsAdjusted(const ContractAdapter<SourceT>& adapter) {
  CONTRACT_REQUIRE(adapter, ScenarioKind::kNormal);
  if (!adapter.unsupportedMode) GTEST_SKIP() << adapter.name << " names no unsupported mode";
  auto source = make(adapter, {ScenarioKind::kNormal, 2});
  ASSERT_TRUE(source);
  auto adjusted = *adapter.unsupportedMode;
  const ModeCheck check = source->validate(adjusted);
  ASSERT_EQ(check.verdict, ModeVerdict::kAdjusted) << modeVerdictName(check.verdict) << ": " << check.reason;
  EXPECT_FALSE(check.reason.empty());
  EXPECT_NE(adjusted, *adapter.unsupportedMode);
  auto again = adjusted;
  EXPECT_EQ(source->validate(again).verdict, ModeVerdict::kValid) << "the adjusted mode must be supported";

  auto calibration = source->configure(*adapter.unsupportedMode);
  ASSERT_TRUE(calibration) << describe(calibration.error());
  ASSERT_TRUE(source->mode());
  EXPECT_EQ(*source->mode(), adjusted);
  EXPECT_EQ(calibration->camera.width, adjusted.width);
  EXPECT_EQ(calibration->camera.height, adjusted.height);
  ASSERT_TRUE(source->start());
  for (int i = 0; i < 2; ++i) {
    typename SourceT::Frame frame;
    ASSERT_NO_FATAL_FAILURE(readIntact(*source, frame));
    const Size size = sizeOf(frame);
    EXPECT_EQ(size.width, adjusted.width);
    EXPECT_EQ(size.height, adjusted.height);
  }
  EXPECT_TRUE(source->stop());
}

template <class SourceT>
void sequenceAndTimeIncrease(const ContractAdapter<SourceT>& adapter) {
  CONTRACT_REQUIRE(adapter, ScenarioKind::kNormal);
  constexpr int kFrames = 20;
  auto source = make(adapter, {ScenarioKind::kNormal, kFrames});
  ASSERT_TRUE(source);
  ASSERT_NO_FATAL_FAILURE(configureAndStart(*source, adapter.mode));
  typename SourceT::Frame previous;
  for (int i = 0; i < kFrames; ++i) {
    SCOPED_TRACE("frame " + std::to_string(i));
    typename SourceT::Frame frame;
    ASSERT_NO_FATAL_FAILURE(readIntact(*source, frame));
    if (i > 0) {
      EXPECT_GT(frame.sequence, previous.sequence);
      EXPECT_GT(frame.sensorTimeNs, previous.sensorTimeNs);
      EXPECT_GE(frame.hostTimeNs, previous.hostTimeNs);
    }
    previous = std::move(frame);
  }
  EXPECT_TRUE(source->stop());
}

template <class SourceT>
void timeoutIsReported(const ContractAdapter<SourceT>& adapter) {
  CONTRACT_REQUIRE(adapter, ScenarioKind::kTimeout);
  const ContractScenario scenario{ScenarioKind::kTimeout, 2, 300};
  auto source = make(adapter, scenario);
  ASSERT_TRUE(source);
  ASSERT_NO_FATAL_FAILURE(configureAndStart(*source, adapter.mode));
  for (int i = 0; i < scenario.frames; ++i) {
    typename SourceT::Frame frame;
    ASSERT_NO_FATAL_FAILURE(readIntact(*source, frame));
  }
  const auto before = std::chrono::steady_clock::now();
  auto late = source->read(scenario.timeoutMs);
  const auto elapsedMs =
      std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - before)
          .count();
  ASSERT_FALSE(late) << "the read that should time out delivered frame " << late->sequence;
  EXPECT_EQ(late.error().code(), ErrorCode::kTimeout) << describe(late.error());
  // Only a loose upper bound: "about the timeout", not a timing test.
  EXPECT_LT(elapsedMs, scenario.timeoutMs + 3000) << "read(" << scenario.timeoutMs << ") blocked too long";
  EXPECT_EQ(source->state(), SourceState::kRunning) << "a timeout must not fail the source";
  EXPECT_TRUE(source->stop());
  EXPECT_EQ(source->state(), SourceState::kStopped);
}

template <class SourceT>
void disconnectAfterN(const ContractAdapter<SourceT>& adapter) {
  CONTRACT_REQUIRE(adapter, ScenarioKind::kDisconnectAfterN);
  const ContractScenario scenario{ScenarioKind::kDisconnectAfterN, 3};
  auto source = make(adapter, scenario);
  ASSERT_TRUE(source);
  ASSERT_NO_FATAL_FAILURE(configureAndStart(*source, adapter.mode));
  std::uint64_t lastSequence = 0;
  for (int i = 0; i < scenario.frames; ++i) {
    SCOPED_TRACE("frame " + std::to_string(i) + " before the disconnect");
    typename SourceT::Frame frame;
    ASSERT_NO_FATAL_FAILURE(readIntact(*source, frame));
    if (i > 0) {
      EXPECT_GT(frame.sequence, lastSequence);
    }
    lastSequence = frame.sequence;
  }
  auto gone = source->read(kReadTimeoutMs);
  ASSERT_FALSE(gone) << "a frame arrived after the disconnect point";
  EXPECT_EQ(gone.error().code(), ErrorCode::kDisconnected) << describe(gone.error());
  EXPECT_EQ(source->state(), SourceState::kFailed);
  auto after = source->read(10);
  ASSERT_FALSE(after);
  EXPECT_EQ(after.error().code(), ErrorCode::kFailedPrecondition) << describe(after.error());
  Status restart = source->start();
  ASSERT_FALSE(restart) << "start() on a failed source succeeded";
  EXPECT_EQ(restart.error().code(), ErrorCode::kFailedPrecondition);
  EXPECT_TRUE(source->stop());
  EXPECT_EQ(source->state(), SourceState::kStopped);
  Status startStale = source->start();
  ASSERT_FALSE(startStale) << "start() after a failure must require configure() first";
  EXPECT_EQ(startStale.error().code(), ErrorCode::kFailedPrecondition);
  // Reconnect is allowed: configure() either reopens the device or says it is still gone.
  auto reconnect = source->configure(adapter.mode);
  if (!reconnect) {
    EXPECT_NE(reconnect.error().code(), ErrorCode::kFailedPrecondition) << describe(reconnect.error());
  }
}

template <class SourceT>
void endOfStreamAfterN(const ContractAdapter<SourceT>& adapter) {
  CONTRACT_REQUIRE(adapter, ScenarioKind::kEndOfStreamAfterN);
  const ContractScenario scenario{ScenarioKind::kEndOfStreamAfterN, 3};
  auto source = make(adapter, scenario);
  ASSERT_TRUE(source);
  ASSERT_NO_FATAL_FAILURE(configureAndStart(*source, adapter.mode));
  for (int i = 0; i < scenario.frames; ++i) {
    typename SourceT::Frame frame;
    ASSERT_NO_FATAL_FAILURE(readIntact(*source, frame));
  }
  for (int i = 0; i < 2; ++i) {
    auto end = source->read(kReadTimeoutMs);
    ASSERT_FALSE(end) << "a frame arrived after the last one";
    EXPECT_EQ(end.error().code(), ErrorCode::kEndOfStream) << describe(end.error());
  }
  EXPECT_EQ(source->state(), SourceState::kRunning);
  EXPECT_TRUE(source->stop());
  EXPECT_EQ(source->state(), SourceState::kStopped);
}

}  // namespace

GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(RangeContractTest);
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(PhotoContractTest);

#define CONTRACT_TESTS(Suite)                \
  TEST_P(Suite, DescribesItself) {           \
    describesItself(GetParam());             \
  }                                          \
  TEST_P(Suite, ConfigureGivesCalibration) { \
    configureGivesCalibration(GetParam());   \
  }                                          \
  TEST_P(Suite, StartStopCycles) {           \
    startStopCycles(GetParam());             \
  }                                          \
  TEST_P(Suite, UnbalancedStop) {            \
    unbalancedStop(GetParam());              \
  }                                          \
  TEST_P(Suite, WrongStateCalls) {           \
    wrongStateCalls(GetParam());             \
  }                                          \
  TEST_P(Suite, UnsupportedModeIsAdjusted) { \
    unsupportedModeIsAdjusted(GetParam());   \
  }                                          \
  TEST_P(Suite, SequenceAndTimeIncrease) {   \
    sequenceAndTimeIncrease(GetParam());     \
  }                                          \
  TEST_P(Suite, Timeout) {                   \
    timeoutIsReported(GetParam());           \
  }                                          \
  TEST_P(Suite, DisconnectAfterN) {          \
    disconnectAfterN(GetParam());            \
  }                                          \
  TEST_P(Suite, EndOfStreamAfterN) {         \
    endOfStreamAfterN(GetParam());           \
  }

CONTRACT_TESTS(RangeContractTest)
CONTRACT_TESTS(PhotoContractTest)

}  // namespace station::contract
