#pragma once
// ReplaySource: a recording standing in for its device (librealsense's playback device). Same DeviceInfo,
// calibration, frames, sequence numbers and events as recorded; EndOfStream at the end.
//
// Behaviour:
// - Supported mode: the first recorded Config's mode. validate() adjusts any other mode to it (a mode
//   without a positive size is Invalid).
// - configure() moves to the next recorded Config with that mode after what was played (so a recorded
//   disconnect + reconfigure replays as such), or, when there is none, rewinds to the first one.
// - Runs: each recorded start() began a run. start() resumes where the last run stopped, or enters the next
//   recorded run when the current one was played to its end.
//   read() returns kEndOfStream at the end of a recorded run (and at the end of the file, or at a recorded
//   re-configure to another mode).
// - Events: a recorded Timeout is returned as kTimeout, a recorded Disconnected as kDisconnected (the source
//   is then Failed; stop() + configure() rewinds), other recorded errors as recorded.
// - Pacing: as fast as possible (default), or real time: each frame is held back until its recorded host-time
//   delta since the previous item (or since start()) has passed, divided by `speed`. When that wait is longer
//   than read()'s timeout, read() waits the timeout and returns kTimeout without consuming the frame.

#include <cstddef>
#include <filesystem>
#include <memory>
#include <string>

#include "core/config.h"
#include "core/result.h"
#include "drivers/api/registry.h"
#include "drivers/api/source.h"
#include "drivers/record/recording_file.h"

namespace station {

// How a recording is played back.
struct ReplayOptions {
  bool realTime = false;   // false: as fast as possible; true: paced by recorded host times
  double speed = 1.0;      // real-time rate multiplier, > 0 (2 = twice as fast)
  std::string deviceId;    // when not empty, replaces the recorded id in info() and frames (registry use)
  RecordingLimits limits;  // parser bounds
};

// Replays a recording. SourceT is RangeSource or PhotoSource; use the aliases below.
template <class SourceT>
class ReplaySource final : public SourceT {
 public:
  using Mode = typename SourceT::Mode;
  using Frame = typename SourceT::Frame;

  // Loads and checks a recording file; kParse (file + offset) when malformed, kInvalidArgument when it holds
  // the other kind of device or no Config record.
  static Result<std::unique_ptr<ReplaySource>> open(const std::filesystem::path& path,
                                                    const ReplayOptions& options = {});
  // The same from a recording already parsed.
  static Result<std::unique_ptr<ReplaySource>> fromRecording(Recording recording,
                                                             const ReplayOptions& options = {});
  ~ReplaySource() override;

  const Recording& recording() const { return recording_; }
  // The mode the recording supports.
  const Mode& recordedMode() const { return recordedMode_; }

 private:
  ReplaySource(Recording recording, DeviceInfo info, std::size_t firstConfig, const ReplayOptions& options);
  ModeCheck doValidate(Mode& mode) const override;
  Result<Calibration> doConfigure(const Mode& mode) override;
  Status doStart() override;
  Result<Frame> doRead(int timeoutMs) override;
  void doStop() override;
  // Real time: waits until an item recorded at recordedHostNs is due; false (after waiting timeoutMs) when it
  // is not due within the timeout. As fast as possible: true at once.
  bool waitUntilDue(std::int64_t recordedHostNs, int timeoutMs);
  // Marks an item as played (for pacing after a pause).
  void played(std::int64_t recordedHostNs);

  Recording recording_;
  ReplayOptions options_;
  Mode recordedMode_;
  std::size_t firstConfig_ = 0;    // index of the first Config item
  std::size_t next_ = 0;           // next item to play
  bool runEnded_ = false;          // the current run was played to its end
  bool haveLast_ = false;          // an item was played since configure()
  std::int64_t lastHostNs_ = 0;    // recorded host time of the last item played
  std::int64_t anchorHostNs_ = 0;  // recorded host time that corresponds to anchorWallNs_
  std::int64_t anchorWallNs_ = 0;  // steady clock when pacing was anchored
};

using ReplayRangeSource = ReplaySource<RangeSource>;
using ReplayPhotoSource = ReplaySource<PhotoSource>;

extern template class ReplaySource<RangeSource>;
extern template class ReplaySource<PhotoSource>;

// Config keys of the "replay" driver: capture.devices[].replay.file (required for replay devices),
// .replay.realTime, .replay.speed.
ConfigSchema replaySchema();
// Adds the "replay" driver for both kinds: the device block's replay.file plays as the device `id`.
Status addReplayDrivers(DriverRegistry& registry);

}  // namespace station
