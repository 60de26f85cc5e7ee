// The driver contract suite on the replay source: recordings written by the real writer from generated
// frames stand in for a device, paced as fast as possible and in real time.
#include <atomic>

#include "drivers/record/replay_source.h"
#include "tests/drivers/contract/contract.h"
#include "tests/drivers/fixtures.h"
#include "tests/support/test_data.h"

namespace station::contract {
namespace {

using testing::RecordingScript;

std::filesystem::path nextRecordingPath(const std::string& tag) {
  static const std::filesystem::path dir = station::testing::makeTempDir("contract_replay");
  static std::atomic<int> counter{0};
  return dir / (tag + "_" + std::to_string(counter++) + ".srec");
}

// Frames and events that make the replay act out a scenario.
template <class FrameT, class MakeFrames>
RecordingScript<FrameT> scriptFor(const ContractScenario& scenario, MakeFrames makeFrames) {
  RecordingScript<FrameT> script;
  const int n = std::max(scenario.frames, 1);
  switch (scenario.kind) {
    case ScenarioKind::kNormal:
      script.frames = makeFrames(n + 5, 1);
      break;
    case ScenarioKind::kTimeout:
      script.frames = makeFrames(scenario.frames, 1);
      script.afterFrames.push_back(Error(ErrorCode::kTimeout, "no frame within the timeout"));
      script.afterEvents = makeFrames(2, 1000);
      break;
    case ScenarioKind::kDisconnectAfterN:
      script.frames = makeFrames(scenario.frames, 1);
      script.afterFrames.push_back(Error(ErrorCode::kDisconnected, "device unplugged"));
      break;
    case ScenarioKind::kEndOfStreamAfterN:
      script.frames = makeFrames(scenario.frames, 1);
      break;
  }
  return script;
}

constexpr std::int64_t kRealTimePeriodNs = 2'000'000;  // 500 fps keeps the real-time runs short

RangeContractAdapter rangeReplay(const std::string& name, bool realTime) {
  RangeContractAdapter adapter;
  adapter.name = name;
  adapter.supported = {ScenarioKind::kNormal, ScenarioKind::kTimeout, ScenarioKind::kDisconnectAfterN,
                       ScenarioKind::kEndOfStreamAfterN};
  adapter.mode = testing::smallRangeMode();
  RangeMode other = adapter.mode;
  other.width += 8;
  other.fps = 60;
  adapter.unsupportedMode = other;
  adapter.makeSource = [realTime, mode = adapter.mode](
                           const ContractScenario& scenario) -> Result<std::unique_ptr<RangeSource>> {
    const std::int64_t period = realTime ? kRealTimePeriodNs : 33'000'000;
    auto script = scriptFor<RangeFrame>(scenario, [&](int count, std::uint64_t first) {
      return testing::makeRangeFrames("head_front", mode, count, first, 1'000'000'000 + first * period,
                                      period);
    });
    const auto path = nextRecordingPath("range");
    STATION_TRY(
        testing::writeRecording(path, testing::testInfo("head_front", DeviceKind::kRange), mode, script));
    ReplayOptions options;
    options.realTime = realTime;
    STATION_ASSIGN_OR_RETURN(auto source, ReplayRangeSource::open(path, options));
    return std::unique_ptr<RangeSource>(std::move(source));
  };
  return adapter;
}

PhotoContractAdapter photoReplay(const std::string& name, bool realTime) {
  PhotoContractAdapter adapter;
  adapter.name = name;
  adapter.supported = {ScenarioKind::kNormal, ScenarioKind::kTimeout, ScenarioKind::kDisconnectAfterN,
                       ScenarioKind::kEndOfStreamAfterN};
  adapter.mode = testing::smallPhotoMode();
  adapter.unsupportedMode = PhotoMode{adapter.mode.width * 2, adapter.mode.height};
  adapter.makeSource = [realTime, mode = adapter.mode](
                           const ContractScenario& scenario) -> Result<std::unique_ptr<PhotoSource>> {
    const std::int64_t period = realTime ? kRealTimePeriodNs : 33'000'000;
    auto script = scriptFor<PhotoFrame>(scenario, [&](int count, std::uint64_t first) {
      return testing::makePhotoFrames("cam_left", mode, count, first, 1'000'000'000 + first * period, period);
    });
    const auto path = nextRecordingPath("photo");
    RecordingWriterOptions writerOptions;
    writerOptions.compressPhotos = true;
    STATION_TRY(testing::writeRecording(path, testing::testInfo("cam_left", DeviceKind::kPhoto), mode, script,
                                        writerOptions));
    ReplayOptions options;
    options.realTime = realTime;
    STATION_ASSIGN_OR_RETURN(auto source, ReplayPhotoSource::open(path, options));
    return std::unique_ptr<PhotoSource>(std::move(source));
  };
  return adapter;
}

INSTANTIATE_TEST_SUITE_P(Replay, RangeContractTest,
                         ::testing::Values(rangeReplay("Fast", false), rangeReplay("RealTime", true)),
                         AdapterName());
INSTANTIATE_TEST_SUITE_P(Replay, PhotoContractTest,
                         ::testing::Values(photoReplay("Fast", false), photoReplay("RealTime", true)),
                         AdapterName());

}  // namespace
}  // namespace station::contract
