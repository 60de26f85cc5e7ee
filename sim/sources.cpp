#include "sim/sources.h"

#include <chrono>
#include <random>
#include <thread>

#include "core/log.h"

namespace station::sim {
namespace {

std::int64_t nowMs() {
  return steadyNowNs() / 1'000'000;
}

void sleepMs(int ms) {
  if (ms > 0) std::this_thread::sleep_for(std::chrono::milliseconds(ms));
}

Result<std::set<std::uint64_t>> frameSet(const Config& device, const std::string& key) {
  std::set<std::uint64_t> out;
  for (double v : device.getDoubleList(key)) {
    if (v < 0 || v != std::floor(v)) {
      return Error(ErrorCode::kInvalidArgument, key + ": frame numbers must be whole numbers >= 0");
    }
    out.insert(static_cast<std::uint64_t>(v));
  }
  return out;
}

// The device's fault outcome as an error, or nothing when a frame should be delivered.
std::optional<Error> faultError(FaultAction action, const DeviceInfo& info, const FaultInjector& faults,
                                int timeoutMs) {
  if (action == FaultAction::kTimeout) {
    sleepMs(timeoutMs);
    return Error(ErrorCode::kTimeout, "sim device '" + info.id + "': no frame within " +
                                          std::to_string(timeoutMs) + " ms (sim fault: timeout/slow)");
  }
  if (action == FaultAction::kDisconnect) {
    return Error(ErrorCode::kDisconnected, "sim device '" + info.id + "' disconnected after " +
                                               std::to_string(faults.delivered()) +
                                               " frames (sim fault disconnect_after)");
  }
  if (action == FaultAction::kEndOfStream) {
    return Error(ErrorCode::kEndOfStream, "sim device '" + info.id + "': the capture of " +
                                              std::to_string(faults.delivered()) +
                                              " frames is over (sim end_after)");
  }
  return std::nullopt;
}

Status reopen(const DeviceInfo& info, FaultInjector& faults) {
  if (faults.disconnected() && !faults.available(nowMs())) {
    return Error(ErrorCode::kDisconnected, "sim device '" + info.id +
                                               "' is still disconnected (sim fault reconnect_after_ms = " +
                                               std::to_string(faults.options().reconnectAfterMs) + ")");
  }
  faults.restart();
  return ok();
}

}  // namespace

SimBoothProvider lazyBooth(SimOptions options) {
  struct State {
    std::mutex mutex;
    SimOptions options;
    std::shared_ptr<const SimBooth> booth;
    std::optional<Error> error;
  };
  auto state = std::make_shared<State>();
  state->options = std::move(options);
  return [state]() -> Result<std::shared_ptr<const SimBooth>> {
    std::lock_guard lock(state->mutex);
    if (state->booth) return state->booth;
    if (state->error) return *state->error;
    auto booth = SimBooth::create(state->options);
    if (!booth) {
      state->error = booth.error();
      return booth.error();
    }
    state->booth = std::move(*booth);
    return state->booth;
  };
}

ConfigSchema simDriverSchema() {
  ConfigSchema s;
  s.addString("capture.devices[].sim.head", "",
              "sim driver: rig head or photo camera this device is (default: its id)");
  ConfigKey timeouts;
  timeouts.path = "capture.devices[].sim.timeout_at";
  timeouts.type = ConfigType::kDoubleList;
  timeouts.defaultValue = "[]";
  timeouts.min = 0;
  timeouts.doc = "sim fault: these read numbers (0-based) time out once";
  s.add(timeouts);
  ConfigKey corrupt = timeouts;
  corrupt.path = "capture.devices[].sim.corrupt_at";
  corrupt.doc = "sim fault: these frame numbers (0-based) arrive with status corrupt";
  s.add(corrupt);
  s.addInt("capture.devices[].sim.disconnect_after", -1, -1, 1'000'000'000, "frames",
           "sim fault: disconnect after this many frames (-1 = never)");
  s.addInt("capture.devices[].sim.end_after", -1, -1, 1'000'000'000, "frames",
           "sim: a finite capture of this many frames, then end of stream (-1 = endless)");
  s.addInt("capture.devices[].sim.plate_frames", 0, 0, 100, "frames",
           "sim camera: the first frames of each run show the empty booth (a background plate)");
  s.addInt("capture.devices[].sim.slow_ms", 0, 0, 60000, "ms", "sim fault: extra latency per frame");
  s.addInt("capture.devices[].sim.reconnect_after_ms", -1, -1, 3'600'000, "ms",
           "sim fault: a disconnected device can be configured again after this (-1 = never)");
  return s;
}

Result<FaultOptions> faultOptionsFromConfig(const Config& device) {
  FaultOptions f;
  STATION_ASSIGN_OR_RETURN(f.timeoutAt, frameSet(device, "sim.timeout_at"));
  STATION_ASSIGN_OR_RETURN(f.corruptAt, frameSet(device, "sim.corrupt_at"));
  f.disconnectAfter = device.getInt("sim.disconnect_after");
  f.endAfter = device.getInt("sim.end_after");
  f.slowMs = static_cast<int>(device.getInt("sim.slow_ms"));
  f.reconnectAfterMs = static_cast<int>(device.getInt("sim.reconnect_after_ms"));
  return f;
}

// ---- range ----

SimRangeSource::SimRangeSource(DeviceInfo info, std::shared_ptr<const SimBooth> booth, std::size_t head,
                               FaultOptions faults)
    : RangeSource(std::move(info)), booth_(std::move(booth)), head_(head), faults_(std::move(faults)) {}

SimRangeSource::~SimRangeSource() {
  (void)stop();
}

ModeCheck SimRangeSource::doValidate(RangeMode& mode) const {
  const RangeHead& head = booth_->rig().heads[head_];
  if (!(mode.fps > 0) || !(mode.minRangeM >= 0) || !(mode.maxRangeM > mode.minRangeM)) {
    return ModeCheck::invalid("fps must be > 0 and 0 <= minRangeM < maxRangeM");
  }
  std::string why;
  if (mode.width != head.camera.width || mode.height != head.camera.height) {
    why = "resolution " + std::to_string(mode.width) + "x" + std::to_string(mode.height) + " -> " +
          std::to_string(head.camera.width) + "x" + std::to_string(head.camera.height) +
          " (the head's sensor)";
    mode.width = head.camera.width;
    mode.height = head.camera.height;
  }
  if (mode.fps > 60.0) {
    why += std::string(why.empty() ? "" : "; ") + "fps " + std::to_string(mode.fps) + " -> 60";
    mode.fps = 60.0;
  }
  return why.empty() ? ModeCheck::valid() : ModeCheck::adjusted(why);
}

Result<Calibration> SimRangeSource::doConfigure(const RangeMode& mode) {
  STATION_TRY(reopen(info(), faults_));
  mode_ = mode;
  Calibration c;
  c.camera = booth_->rig().heads[head_].camera;
  c.depthScaleMetres = 0.001;
  return c;
}

Status SimRangeSource::doStart() {
  sequence_ = 0;
  return ok();
}

Result<RangeFrame> SimRangeSource::doRead(int timeoutMs) {
  const FaultAction action = faults_.nextRead(timeoutMs, nowMs());
  if (auto error = faultError(action, info(), faults_, timeoutMs)) return *error;
  sleepMs(faults_.options().slowMs);
  const std::uint64_t frameIndex = sequence_;
  STATION_ASSIGN_OR_RETURN(DegradedFrame degraded,
                           booth_->rangeFrame(head_, frameIndex, mode_.minRangeM, mode_.maxRangeM));
  RangeFrame frame;
  frame.deviceId = info().id;
  frame.sequence = sequence_++;
  const double periodNs = 1e9 / mode_.fps;
  frame.sensorTimeNs = static_cast<std::int64_t>((static_cast<double>(frameIndex) + 1.0) * periodNs);
  frame.hostTimeNs = steadyNowNs();
  frame.depth = std::move(degraded.depth);
  if (action == FaultAction::kDeliverCorrupt) {
    // A damaged transfer: a band of rows overwritten with seeded garbage.
    frame.status = FrameStatus::kCorrupt;
    std::mt19937_64 rng(frameSeed(booth_->options().seed ^ 0xC0FFEEull, head_, frameIndex));
    const int h = frame.depth.height();
    for (int y = h / 3; y < 2 * h / 3; ++y) {
      for (int x = 0; x < frame.depth.width(); ++x)
        frame.depth.at(x, y) = static_cast<std::uint16_t>(rng());
    }
  }
  return frame;
}

void SimRangeSource::doStop() {}

// ---- photo ----

SimPhotoSource::SimPhotoSource(DeviceInfo info, std::shared_ptr<const SimBooth> booth, std::size_t photo,
                               FaultOptions faults, int plateFrames)
    : PhotoSource(std::move(info)),
      booth_(std::move(booth)),
      photo_(photo),
      faults_(std::move(faults)),
      plateFrames_(plateFrames) {}

SimPhotoSource::~SimPhotoSource() {
  (void)stop();
}

ModeCheck SimPhotoSource::doValidate(PhotoMode& mode) const {
  const CameraModel& camera = booth_->rig().photos[photo_].camera;
  if (mode.width == camera.width && mode.height == camera.height) return ModeCheck::valid();
  const std::string why = "resolution " + std::to_string(mode.width) + "x" + std::to_string(mode.height) +
                          " -> " + std::to_string(camera.width) + "x" + std::to_string(camera.height) +
                          " (the camera's sensor)";
  mode.width = camera.width;
  mode.height = camera.height;
  return ModeCheck::adjusted(why);
}

Result<Calibration> SimPhotoSource::doConfigure(const PhotoMode&) {
  STATION_TRY(reopen(info(), faults_));
  Calibration c;
  c.camera = booth_->rig().photos[photo_].camera;
  return c;
}

Status SimPhotoSource::doStart() {
  sequence_ = 0;
  return ok();
}

Result<PhotoFrame> SimPhotoSource::doRead(int timeoutMs) {
  const FaultAction action = faults_.nextRead(timeoutMs, nowMs());
  if (auto error = faultError(action, info(), faults_, timeoutMs)) return *error;
  sleepMs(faults_.options().slowMs);
  PhotoFrame frame;
  if (sequence_ < static_cast<std::uint64_t>(plateFrames_)) {
    STATION_ASSIGN_OR_RETURN(frame.rgb, booth_->backgroundPlate(photo_));
  } else {
    STATION_ASSIGN_OR_RETURN(auto photo, booth_->photo(photo_));
    frame.rgb = *photo;
  }
  frame.deviceId = info().id;
  frame.sequence = sequence_;
  frame.sensorTimeNs = static_cast<std::int64_t>(sequence_ + 1) * 100'000'000;
  ++sequence_;
  frame.hostTimeNs = steadyNowNs();
  if (action == FaultAction::kDeliverCorrupt) {
    frame.status = FrameStatus::kCorrupt;
    const int h = frame.rgb.height();
    for (int y = h / 2; y < h; ++y)
      std::fill(frame.rgb.row(y), frame.rgb.row(y) + 3 * frame.rgb.width(), 0);
  }
  return frame;
}

void SimPhotoSource::doStop() {}

// ---- registry ----

Status registerSimDrivers(DriverRegistry& registry, SimBoothProvider boothProvider) {
  auto deviceName = [](const Config& device) {
    const std::string head = device.getString("sim.head");
    return head.empty() ? device.getString("id") : head;
  };
  auto info = [](const Config& device, DeviceKind kind) {
    DeviceInfo i;
    i.id = device.getString("id");
    i.driver = "sim";
    i.model = kind == DeviceKind::kRange ? "sim range head" : "sim camera";
    i.serial = "sim-" + i.id;
    i.firmware = "sim 1";
    i.kind = kind;
    return i;
  };
  STATION_TRY(registry.addRange(
      "sim", [boothProvider, deviceName, info](const Config& device) -> Result<std::unique_ptr<RangeSource>> {
        STATION_ASSIGN_OR_RETURN(std::shared_ptr<const SimBooth> booth, boothProvider());
        const std::string name = deviceName(device);
        const auto head = booth->headIndex(name);
        if (!head) {
          return Error(ErrorCode::kNotFound, "sim.head: the sim rig has no range head '" + name +
                                                 "' (heads are named like " +
                                                 booth->rig().heads.front().name + ")");
        }
        STATION_ASSIGN_OR_RETURN(FaultOptions faults, faultOptionsFromConfig(device));
        return std::unique_ptr<RangeSource>(
            new SimRangeSource(info(device, DeviceKind::kRange), booth, *head, std::move(faults)));
      }));
  return registry.addPhoto(
      "sim", [boothProvider, deviceName, info](const Config& device) -> Result<std::unique_ptr<PhotoSource>> {
        STATION_ASSIGN_OR_RETURN(std::shared_ptr<const SimBooth> booth, boothProvider());
        const std::string name = deviceName(device);
        const auto photo = booth->photoIndex(name);
        if (!photo) {
          return Error(ErrorCode::kNotFound,
                       "sim.head: the sim rig has no photo camera '" + name +
                           "' (body_front, body_left, body_right, body_back, face_front, "
                           "face_side)");
        }
        STATION_ASSIGN_OR_RETURN(FaultOptions faults, faultOptionsFromConfig(device));
        return std::unique_ptr<PhotoSource>(
            new SimPhotoSource(info(device, DeviceKind::kPhoto), booth, *photo, std::move(faults),
                               static_cast<int>(device.getInt("sim.plate_frames"))));
      });
}

}  // namespace station::sim
