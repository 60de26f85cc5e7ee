#pragma once
// Sources: the one interface of range heads and cameras, real, simulated or replayed. The public lifecycle
// methods do the bookkeeping and the state machine; adapters fill the private do* hooks (libcamera's
// pipeline-handler style). A source is driven by one thread at a time.
//
// Lifecycle: validate(mode) -> configure(mode) -> start() -> read(timeoutMs)... -> stop().
// States: Idle -> Configured -> Running -> Stopped | Failed.
//   validate   any state, never changes it. Valid, Adjusted (mode edited in place) or Invalid.
//   configure  Idle, Configured or Stopped -> Configured. The mode is validated first: an Adjusted mode is
//              logged and used (see mode()), an Invalid one fails with kInvalidArgument and leaves the state.
//              Running or Failed -> kFailedPrecondition (stop() first).
//   start      Configured, or Stopped with a configuration still valid -> Running. Else kFailedPrecondition.
//   read       Running only, else kFailedPrecondition.
//              kTimeout: nothing arrived within timeoutMs; stays Running.
//              kEndOfStream: a finite source is exhausted; stays Running, and every later read returns
//                kEndOfStream without asking the adapter until the next start().
//              kDisconnected or any other error: -> Failed (the error is returned once; later reads give
//                kFailedPrecondition naming it).
//   stop       any state, idempotent. Running or Failed -> Stopped (the hook runs once); else a no-op.
// Reconnect: allowed. A Failed source is recovered with stop() then configure() (the adapter re-opens the
//   device; while it is still gone configure fails, typically with kDisconnected, and the source stays
//   Stopped) then start(). A source stopped after a failure must be configured again before start().
// Checks on what the adapter delivers (a violation is an adapter bug: kInternal, -> Failed):
//   deviceId == info().id; sequence and sensorTimeNs strictly increasing and hostTimeNs non-decreasing
//   within one start..stop run (a restart may reset device counters); Ok and Partial frames have the size of
//   the configured mode (Corrupt frames may be empty).
// Adapters holding a device should call stop() in their destructor (the base cannot call hooks there).

#include <cstdint>
#include <optional>
#include <string>

#include "core/result.h"
#include "drivers/api/device.h"
#include "drivers/api/frame.h"
#include "drivers/api/mode.h"

namespace station {

// Where a source is in its lifecycle.
enum class SourceState { kIdle, kConfigured, kRunning, kStopped, kFailed };

// Short stable name ("idle", "configured", "running", "stopped", "failed").
const char* sourceStateName(SourceState state);

// The lifecycle and checks shared by every source of one kind; ModeT/FrameT are RangeMode/RangeFrame or
// PhotoMode/PhotoFrame. Use RangeSource and PhotoSource, not this template.
template <class ModeT, class FrameT>
class Source {
 public:
  using Mode = ModeT;
  using Frame = FrameT;

  virtual ~Source() = default;
  Source(const Source&) = delete;
  Source& operator=(const Source&) = delete;

  // Identity of the device (id, driver, model, serial, firmware, kind).
  const DeviceInfo& info() const { return info_; }
  SourceState state() const { return state_; }

  // Checks a mode; Adjusted edits `mode` to the nearest supported one. Any state.
  ModeCheck validate(Mode& mode) const;
  // Validates (adjusting if needed) and applies a mode; returns the calibration for that mode.
  Result<Calibration> configure(const Mode& mode);
  // Starts streaming with the configured mode.
  Status start();
  // The next frame, waiting at most timeoutMs (>= 0) milliseconds.
  Result<Frame> read(int timeoutMs);
  // Stops streaming; idempotent, fine in any state.
  Status stop();

  // The configured (possibly adjusted) mode; nullopt before a successful configure().
  const std::optional<Mode>& mode() const { return mode_; }
  // The calibration returned by the last successful configure(); nullopt before.
  const std::optional<Calibration>& calibration() const { return calibration_; }

 protected:
  explicit Source(DeviceInfo info) : info_(std::move(info)) {}
  // For adapters that learn model/serial/firmware only when opening the device (the id must not change).
  void updateInfo(DeviceInfo info);

 private:
  // Valid / Adjusted (edit mode to the nearest supported) / Invalid. Must not change device state.
  virtual ModeCheck doValidate(Mode& mode) const = 0;
  // Applies a mode that doValidate accepted as Valid; opens or re-opens the device as needed.
  virtual Result<Calibration> doConfigure(const Mode& mode) = 0;
  // Starts streaming.
  virtual Status doStart() = 0;
  // Delivers the next frame or kTimeout / kDisconnected / kEndOfStream / another error.
  virtual Result<Frame> doRead(int timeoutMs) = 0;
  // Stops streaming and releases what doStart took; called once per Running/Failed -> Stopped.
  virtual void doStop() = 0;

  Status checkFrame(const Frame& frame) const;
  Status fail(const Error& error);

  DeviceInfo info_;
  SourceState state_ = SourceState::kIdle;
  std::optional<Mode> mode_;
  std::optional<Calibration> calibration_;
  bool configValid_ = false;      // a configure() succeeded and no failure happened since
  bool endOfStream_ = false;      // the adapter said kEndOfStream during this run
  std::optional<Error> failure_;  // why the source is Failed
  bool haveLast_ = false;         // a frame was delivered in this run
  std::uint64_t lastSequence_ = 0;
  std::int64_t lastSensorTimeNs_ = 0;
  std::int64_t lastHostTimeNs_ = 0;
};

// A range head: delivers RangeFrame depth images. Adapters derive from this and fill the hooks.
class RangeSource : public Source<RangeMode, RangeFrame> {
 protected:
  using Source::Source;
};

// A camera: delivers PhotoFrame colour images. Adapters derive from this and fill the hooks.
class PhotoSource : public Source<PhotoMode, PhotoFrame> {
 protected:
  using Source::Source;
};

extern template class Source<RangeMode, RangeFrame>;
extern template class Source<PhotoMode, PhotoFrame>;

}  // namespace station
