#include "drivers/api/source.h"

#include "core/log.h"

namespace station {

const char* sourceStateName(SourceState state) {
  switch (state) {
    case SourceState::kIdle:
      return "idle";
    case SourceState::kConfigured:
      return "configured";
    case SourceState::kRunning:
      return "running";
    case SourceState::kStopped:
      return "stopped";
    case SourceState::kFailed:
      return "failed";
  }
  return "unknown";
}

namespace {

struct ImageShape {
  int width = 0;
  int height = 0;
  int channels = 0;
  bool empty = true;
};

ImageShape shapeOf(const RangeFrame& frame) {
  return {frame.depth.width(), frame.depth.height(), frame.depth.channels(), frame.depth.empty()};
}
ImageShape shapeOf(const PhotoFrame& frame) {
  return {frame.rgb.width(), frame.rgb.height(), frame.rgb.channels(), frame.rgb.empty()};
}
int channelsOf(const RangeMode&) {
  return 1;
}
int channelsOf(const PhotoMode&) {
  return 3;
}

std::string describe(const DeviceInfo& info) {
  return "device '" + info.id + "' (driver " + info.driver + ")";
}

Error wrongState(const DeviceInfo& info, const char* call, SourceState state, const char* needed) {
  return Error(ErrorCode::kFailedPrecondition,
               describe(info) + ": " + call + "() called while " + sourceStateName(state) + "; " + needed);
}

}  // namespace

template <class ModeT, class FrameT>
void Source<ModeT, FrameT>::updateInfo(DeviceInfo info) {
  if (info.id != info_.id) {
    logger("drivers")->error("{}: adapter tried to change the device id to '{}'; kept", describe(info_),
                             info.id);
    info.id = info_.id;
  }
  info_ = std::move(info);
}

template <class ModeT, class FrameT>
ModeCheck Source<ModeT, FrameT>::validate(Mode& mode) const {
  const Mode asked = mode;
  ModeCheck check = doValidate(mode);
  if (check.verdict == ModeVerdict::kValid && !(mode == asked)) {
    // An adapter that edits the mode but says Valid would hide the change from the caller.
    check = ModeCheck::adjusted("mode changed by the device without a reason");
  }
  if (check.verdict == ModeVerdict::kAdjusted) {
    logger("drivers")->info("{}: mode {} adjusted to {}: {}", describe(info_), toString(asked),
                            toString(mode), check.reason);
  }
  return check;
}

template <class ModeT, class FrameT>
Result<Calibration> Source<ModeT, FrameT>::configure(const Mode& requested) {
  if (state_ == SourceState::kRunning) return wrongState(info_, "configure", state_, "call stop() first");
  if (state_ == SourceState::kFailed) {
    return wrongState(info_, "configure", state_, "call stop() first, then configure() to reconnect");
  }
  Mode mode = requested;
  const ModeCheck check = validate(mode);
  if (check.verdict == ModeVerdict::kInvalid) {
    return Error(ErrorCode::kInvalidArgument,
                 describe(info_) + ": mode " + toString(requested) + " is not supported: " + check.reason);
  }
  configValid_ = false;
  auto calibration = doConfigure(mode);
  if (!calibration) {
    // The previous configuration may be half-replaced in the device: nothing is startable any more.
    if (state_ == SourceState::kConfigured) state_ = SourceState::kIdle;
    mode_.reset();
    calibration_.reset();
    return calibration.error().withContext(describe(info_) + ": configure");
  }
  const CameraModel& camera = calibration->camera;
  if (camera.width != mode.width || camera.height != mode.height) {
    return Error(ErrorCode::kInternal,
                 describe(info_) + ": adapter returned a " + std::to_string(camera.width) + "x" +
                     std::to_string(camera.height) + " calibration for mode " + toString(mode));
  }
  mode_ = mode;
  calibration_ = *calibration;
  configValid_ = true;
  state_ = SourceState::kConfigured;
  return calibration;
}

template <class ModeT, class FrameT>
Status Source<ModeT, FrameT>::start() {
  const bool startable =
      state_ == SourceState::kConfigured || (state_ == SourceState::kStopped && configValid_);
  if (!startable) {
    return wrongState(info_, "start", state_,
                      state_ == SourceState::kRunning ? "it is already running" : "call configure() first");
  }
  STATION_TRY(doStart());
  haveLast_ = false;
  endOfStream_ = false;
  state_ = SourceState::kRunning;
  return ok();
}

template <class ModeT, class FrameT>
Status Source<ModeT, FrameT>::fail(const Error& error) {
  failure_ = error;
  configValid_ = false;
  state_ = SourceState::kFailed;
  return error;
}

template <class ModeT, class FrameT>
Status Source<ModeT, FrameT>::checkFrame(const Frame& frame) const {
  const std::string where = describe(info_) + ": adapter delivered frame " + std::to_string(frame.sequence);
  if (frame.deviceId != info_.id) {
    return Error(ErrorCode::kInternal, where + " with device id '" + frame.deviceId + "'");
  }
  if (haveLast_) {
    if (frame.sequence <= lastSequence_) {
      return Error(ErrorCode::kInternal, where + " after frame " + std::to_string(lastSequence_) +
                                             " (sequence must increase strictly)");
    }
    if (frame.sensorTimeNs <= lastSensorTimeNs_) {
      return Error(ErrorCode::kInternal, where + " with sensor time " + std::to_string(frame.sensorTimeNs) +
                                             " ns, not after " + std::to_string(lastSensorTimeNs_) + " ns");
    }
    if (frame.hostTimeNs < lastHostTimeNs_) {
      return Error(ErrorCode::kInternal, where + " with host time " + std::to_string(frame.hostTimeNs) +
                                             " ns, before " + std::to_string(lastHostTimeNs_) + " ns");
    }
  }
  if (frame.status != FrameStatus::kCorrupt) {
    const ImageShape shape = shapeOf(frame);
    if (shape.width != mode_->width || shape.height != mode_->height ||
        shape.channels != channelsOf(*mode_)) {
      return Error(ErrorCode::kInternal,
                   where + " of " + std::to_string(shape.width) + "x" + std::to_string(shape.height) + "x" +
                       std::to_string(shape.channels) + " pixels for mode " + toString(*mode_));
    }
  }
  return ok();
}

template <class ModeT, class FrameT>
Result<FrameT> Source<ModeT, FrameT>::read(int timeoutMs) {
  if (state_ == SourceState::kFailed) {
    return wrongState(
        info_, "read", state_,
        ("it failed earlier (" + failure_->message() + "); call stop() then configure()").c_str());
  }
  if (state_ != SourceState::kRunning) return wrongState(info_, "read", state_, "call start() first");
  if (timeoutMs < 0) {
    return Error(ErrorCode::kInvalidArgument,
                 describe(info_) + ": read() timeout " + std::to_string(timeoutMs) + " ms is negative");
  }
  if (endOfStream_) return Error(ErrorCode::kEndOfStream, describe(info_) + ": no more frames");
  Result<Frame> frame = doRead(timeoutMs);
  if (!frame) {
    const ErrorCode code = frame.error().code();
    if (code == ErrorCode::kTimeout) return frame;
    if (code == ErrorCode::kEndOfStream) {
      endOfStream_ = true;
      return frame;
    }
    logger("drivers")->debug("{}: read failed, source is now failed: {}", describe(info_),
                             frame.error().toString());
    return fail(frame.error()).error();
  }
  if (Status check = checkFrame(*frame); !check) {
    logger("drivers")->error("{}", check.error().message());
    return fail(check.error()).error();
  }
  haveLast_ = true;
  lastSequence_ = frame->sequence;
  lastSensorTimeNs_ = frame->sensorTimeNs;
  lastHostTimeNs_ = frame->hostTimeNs;
  return frame;
}

template <class ModeT, class FrameT>
Status Source<ModeT, FrameT>::stop() {
  if (state_ != SourceState::kRunning && state_ != SourceState::kFailed) return ok();
  doStop();
  state_ = SourceState::kStopped;
  return ok();
}

template class Source<RangeMode, RangeFrame>;
template class Source<PhotoMode, PhotoFrame>;

}  // namespace station
