#include "drivers/record/replay_source.h"

#include <chrono>
#include <cmath>
#include <thread>
#include <type_traits>

namespace station {

namespace {

template <class SourceT>
constexpr DeviceKind kindOf() {
  return std::is_same_v<SourceT, RangeSource> ? DeviceKind::kRange : DeviceKind::kPhoto;
}

Result<RangeFrame> decode(const Recording& recording, const RecordingFrame& frame, RangeFrame*) {
  return recording.decodeRange(frame);
}
Result<PhotoFrame> decode(const Recording& recording, const RecordingFrame& frame, PhotoFrame*) {
  return recording.decodePhoto(frame);
}

void sleepNs(std::int64_t ns) {
  if (ns > 0) std::this_thread::sleep_for(std::chrono::nanoseconds(ns));
}

}  // namespace

template <class SourceT>
Result<std::unique_ptr<ReplaySource<SourceT>>> ReplaySource<SourceT>::open(const std::filesystem::path& path,
                                                                           const ReplayOptions& options) {
  STATION_ASSIGN_OR_RETURN(Recording recording, Recording::load(path, options.limits));
  return fromRecording(std::move(recording), options);
}

template <class SourceT>
Result<std::unique_ptr<ReplaySource<SourceT>>> ReplaySource<SourceT>::fromRecording(
    Recording recording, const ReplayOptions& options) {
  constexpr DeviceKind kind = kindOf<SourceT>();
  if (recording.info().kind != kind) {
    return Error(ErrorCode::kInvalidArgument, recording.name() + " records a " +
                                                  deviceKindName(recording.info().kind) + " device ('" +
                                                  recording.info().id + "'), not a " + deviceKindName(kind) +
                                                  " device: replay it as that kind");
  }
  if (!(options.speed > 0) || !std::isfinite(options.speed)) {
    return Error(ErrorCode::kInvalidArgument,
                 "replay speed " + std::to_string(options.speed) + " must be a finite number > 0");
  }
  const auto& items = recording.items();
  std::size_t firstConfig = items.size();
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (std::holds_alternative<RecordingConfig>(items[i])) {
      firstConfig = i;
      break;
    }
  }
  if (firstConfig == items.size()) {
    return Error(
        ErrorCode::kInvalidArgument,
        recording.name() + " has no Config record (the source was never configured): nothing to replay");
  }
  DeviceInfo info = recording.info();
  if (!options.deviceId.empty()) info.id = options.deviceId;
  return std::unique_ptr<ReplaySource>(
      new ReplaySource(std::move(recording), std::move(info), firstConfig, options));
}

template <class SourceT>
ReplaySource<SourceT>::ReplaySource(Recording recording, DeviceInfo info, std::size_t firstConfig,
                                    const ReplayOptions& options)
    : SourceT(std::move(info)),
      recording_(std::move(recording)),
      options_(options),
      recordedMode_(std::get<Mode>(std::get<RecordingConfig>(recording_.items()[firstConfig]).mode)),
      firstConfig_(firstConfig) {}

template <class SourceT>
ReplaySource<SourceT>::~ReplaySource() {
  (void)this->stop();
}

template <class SourceT>
ModeCheck ReplaySource<SourceT>::doValidate(Mode& mode) const {
  if (mode == recordedMode_) return ModeCheck::valid();
  if (mode.width <= 0 || mode.height <= 0) {
    return ModeCheck::invalid("image size " + std::to_string(mode.width) + "x" + std::to_string(mode.height) +
                              " is not positive");
  }
  mode = recordedMode_;
  return ModeCheck::adjusted("a replay delivers only the recorded mode " + toString(recordedMode_));
}

template <class SourceT>
Result<Calibration> ReplaySource<SourceT>::doConfigure(const Mode&) {
  const auto& items = recording_.items();
  std::size_t config = firstConfig_;
  for (std::size_t i = next_; i < items.size(); ++i) {
    const auto* c = std::get_if<RecordingConfig>(&items[i]);
    if (!c) continue;
    if (std::get<Mode>(c->mode) == recordedMode_) config = i;
    break;
  }
  next_ = config + 1;
  runEnded_ = false;
  haveLast_ = false;
  return std::get<RecordingConfig>(items[config]).calibration;
}

template <class SourceT>
Status ReplaySource<SourceT>::doStart() {
  const auto& items = recording_.items();
  if (runEnded_) {
    // Enter the next recorded run; a re-configure to another mode ends the replay.
    while (next_ < items.size()) {
      if (std::holds_alternative<RecordingStart>(items[next_])) break;
      const auto* c = std::get_if<RecordingConfig>(&items[next_]);
      if (c && !(std::get<Mode>(c->mode) == recordedMode_)) break;
      ++next_;
    }
    runEnded_ = false;
  }
  std::optional<std::int64_t> anchor;
  if (next_ < items.size()) {
    if (const auto* start = std::get_if<RecordingStart>(&items[next_])) {
      anchor = start->hostTimeNs;
      played(start->hostTimeNs);
      ++next_;
    }
  }
  if (!anchor && haveLast_) anchor = lastHostNs_;
  anchorWallNs_ = steadyNowNs();
  anchorHostNs_ = anchor.value_or(0);
  if (!anchor) {
    // Nothing to measure the first item's delay from: it is due at once.
    for (std::size_t i = next_; i < items.size() && !anchor; ++i) {
      if (const auto* f = std::get_if<RecordingFrame>(&items[i])) anchor = f->header.hostTimeNs;
      if (const auto* e = std::get_if<RecordingEvent>(&items[i])) anchor = e->hostTimeNs;
    }
    anchorHostNs_ = anchor.value_or(0);
  }
  return ok();
}

template <class SourceT>
void ReplaySource<SourceT>::played(std::int64_t recordedHostNs) {
  haveLast_ = true;
  lastHostNs_ = recordedHostNs;
}

template <class SourceT>
bool ReplaySource<SourceT>::waitUntilDue(std::int64_t recordedHostNs, int timeoutMs) {
  if (!options_.realTime) return true;
  const double deltaNs = static_cast<double>(recordedHostNs - anchorHostNs_) / options_.speed;
  const std::int64_t dueNs = anchorWallNs_ + static_cast<std::int64_t>(std::max(0.0, deltaNs));
  const std::int64_t waitNs = dueNs - steadyNowNs();
  const std::int64_t timeoutNs = std::int64_t{timeoutMs} * 1'000'000;
  if (waitNs > timeoutNs) {
    sleepNs(timeoutNs);
    return false;
  }
  sleepNs(waitNs);
  return true;
}

template <class SourceT>
Result<typename SourceT::Frame> ReplaySource<SourceT>::doRead(int timeoutMs) {
  const auto& items = recording_.items();
  while (next_ < items.size()) {
    const RecordingItem& item = items[next_];
    if (std::holds_alternative<RecordingStart>(item)) break;  // the recorded run ended here
    if (const auto* c = std::get_if<RecordingConfig>(&item)) {
      if (!(std::get<Mode>(c->mode) == recordedMode_)) break;
      ++next_;
      continue;
    }
    if (const auto* f = std::get_if<RecordingFrame>(&item)) {
      if (!waitUntilDue(f->header.hostTimeNs, timeoutMs)) {
        return Error(ErrorCode::kTimeout, recording_.name() + ": next recorded frame is not due within " +
                                              std::to_string(timeoutMs) + " ms");
      }
      Result<Frame> frame = decode(recording_, *f, static_cast<Frame*>(nullptr));
      if (!frame) return frame;
      ++next_;
      played(f->header.hostTimeNs);
      frame->deviceId = this->info().id;
      return frame;
    }
    const auto& event = std::get<RecordingEvent>(item);
    if (!waitUntilDue(event.hostTimeNs, timeoutMs)) {
      return Error(ErrorCode::kTimeout, recording_.name() + ": next recorded event is not due within " +
                                            std::to_string(timeoutMs) + " ms");
    }
    ++next_;
    played(event.hostTimeNs);
    return Error(event.error.code(), "replayed from " + recording_.name() + ": " + event.error.message());
  }
  runEnded_ = true;
  return Error(ErrorCode::kEndOfStream, recording_.name() + ": end of the recorded run");
}

template <class SourceT>
void ReplaySource<SourceT>::doStop() {}

template class ReplaySource<RangeSource>;
template class ReplaySource<PhotoSource>;

ConfigSchema replaySchema() {
  ConfigSchema s;
  s.addString("capture.devices[].replay.file", "", "recording to play (replay driver), path");
  s.addBool("capture.devices[].replay.realTime", false,
            "replay driver: pace frames by their recorded times (false: as fast as possible)");
  s.addDouble("capture.devices[].replay.speed", 1.0, 0.01, 100.0, "x",
              "replay driver: real-time rate multiplier");
  return s;
}

namespace {

Result<ReplayOptions> replayOptionsFrom(const Config& device) {
  ReplayOptions options;
  options.realTime = device.getBool("replay.realTime");
  options.speed = device.getDouble("replay.speed");
  options.deviceId = device.getString("id");
  if (device.getString("replay.file").empty()) {
    return Error(ErrorCode::kInvalidArgument, "replay.file is empty: name the recording to play");
  }
  return options;
}

}  // namespace

Status addReplayDrivers(DriverRegistry& registry) {
  STATION_TRY(registry.addRange("replay", [](const Config& device) -> Result<std::unique_ptr<RangeSource>> {
    STATION_ASSIGN_OR_RETURN(ReplayOptions options, replayOptionsFrom(device));
    STATION_ASSIGN_OR_RETURN(auto source, ReplayRangeSource::open(device.getString("replay.file"), options));
    return std::unique_ptr<RangeSource>(std::move(source));
  }));
  return registry.addPhoto("replay", [](const Config& device) -> Result<std::unique_ptr<PhotoSource>> {
    STATION_ASSIGN_OR_RETURN(ReplayOptions options, replayOptionsFrom(device));
    STATION_ASSIGN_OR_RETURN(auto source, ReplayPhotoSource::open(device.getString("replay.file"), options));
    return std::unique_ptr<PhotoSource>(std::move(source));
  });
}

}  // namespace station
