#pragma once
// RecordingSource: a decorator that wraps any source and writes everything it delivers to a recording file
// (device info, each configure's mode + calibration, each start, every frame, every Timeout / Disconnected /
// EndOfStream) while passing it on unchanged (librealsense's record device).

#include <filesystem>
#include <memory>

#include "core/result.h"
#include "drivers/api/source.h"
#include "drivers/record/recording_file.h"

namespace station {

// Records a source. SourceT is RangeSource or PhotoSource; use the aliases below.
template <class SourceT>
class RecordingSource final : public SourceT {
 public:
  using Mode = typename SourceT::Mode;
  using Frame = typename SourceT::Frame;

  // Wraps `inner` (any state is fine, Idle is usual) and starts the recording at `path`. The decorator has
  // the inner source's DeviceInfo.
  static Result<std::unique_ptr<RecordingSource>> create(std::unique_ptr<SourceT> inner,
                                                         const std::filesystem::path& path,
                                                         const RecordingWriterOptions& options = {});
  // Stops and finishes the recording (errors are logged).
  ~RecordingSource() override;

  // Stops the source and closes the recording (renamed to its final path). Afterwards configure() fails
  // with kFailedPrecondition. Idempotent.
  Status finish();
  // The wrapped source.
  const SourceT& inner() const { return *inner_; }
  // Where the recording goes.
  const std::filesystem::path& path() const { return writer_.path(); }

 private:
  RecordingSource(std::unique_ptr<SourceT> inner, RecordingWriter writer);
  ModeCheck doValidate(Mode& mode) const override;
  Result<Calibration> doConfigure(const Mode& mode) override;
  Status doStart() override;
  Result<Frame> doRead(int timeoutMs) override;
  void doStop() override;
  Error writeFailed(const Error& error);

  std::unique_ptr<SourceT> inner_;
  RecordingWriter writer_;
  bool finished_ = false;
};

using RecordingRangeSource = RecordingSource<RangeSource>;
using RecordingPhotoSource = RecordingSource<PhotoSource>;

extern template class RecordingSource<RangeSource>;
extern template class RecordingSource<PhotoSource>;

}  // namespace station
