#include "drivers/record/recording_source.h"

#include "core/log.h"

namespace station {

template <class SourceT>
Result<std::unique_ptr<RecordingSource<SourceT>>> RecordingSource<SourceT>::create(
    std::unique_ptr<SourceT> inner, const std::filesystem::path& path,
    const RecordingWriterOptions& options) {
  if (!inner)
    return Error(ErrorCode::kInvalidArgument, "recording " + path.string() + ": no source to record");
  STATION_ASSIGN_OR_RETURN(RecordingWriter writer, RecordingWriter::create(path, inner->info(), options));
  // A source configured before it was wrapped: its mode must still be in the file for the replay.
  if (inner->mode() && inner->calibration()) {
    STATION_TRY(writer.writeConfig(*inner->mode(), *inner->calibration()));
  }
  return std::unique_ptr<RecordingSource>(new RecordingSource(std::move(inner), std::move(writer)));
}

template <class SourceT>
RecordingSource<SourceT>::RecordingSource(std::unique_ptr<SourceT> inner, RecordingWriter writer)
    : SourceT(inner->info()), inner_(std::move(inner)), writer_(std::move(writer)) {}

template <class SourceT>
RecordingSource<SourceT>::~RecordingSource() {
  if (Status status = finish(); !status) {
    logger("drivers")->error("recording {} lost: {}", writer_.path().string(), status.error().toString());
  }
}

template <class SourceT>
Status RecordingSource<SourceT>::finish() {
  if (finished_) return ok();
  finished_ = true;
  (void)this->stop();
  (void)inner_->stop();
  return writer_.close();
}

template <class SourceT>
Error RecordingSource<SourceT>::writeFailed(const Error& error) {
  // A recording with a hole would replay as something the device never did: stop the source instead.
  logger("drivers")->error("recording {}: {}", writer_.path().string(), error.toString());
  return error.withContext("recording " + writer_.path().string());
}

template <class SourceT>
ModeCheck RecordingSource<SourceT>::doValidate(Mode& mode) const {
  return inner_->validate(mode);
}

template <class SourceT>
Result<Calibration> RecordingSource<SourceT>::doConfigure(const Mode& mode) {
  if (finished_) {
    return Error(ErrorCode::kFailedPrecondition, "recording " + writer_.path().string() + " is finished");
  }
  // After an inner failure the outer state machine went through stop(); the inner one must follow.
  (void)inner_->stop();
  STATION_ASSIGN_OR_RETURN(Calibration calibration, inner_->configure(mode));
  if (Status written = writer_.writeConfig(*inner_->mode(), calibration); !written)
    return writeFailed(written.error());
  return calibration;
}

template <class SourceT>
Status RecordingSource<SourceT>::doStart() {
  if (finished_) {
    return Error(ErrorCode::kFailedPrecondition, "recording " + writer_.path().string() + " is finished");
  }
  STATION_TRY(inner_->start());
  if (Status written = writer_.writeStart(steadyNowNs()); !written) {
    (void)inner_->stop();
    return writeFailed(written.error());
  }
  return ok();
}

template <class SourceT>
Result<typename SourceT::Frame> RecordingSource<SourceT>::doRead(int timeoutMs) {
  Result<Frame> frame = inner_->read(timeoutMs);
  const Status written =
      frame ? writer_.writeFrame(*frame) : writer_.writeEvent(frame.error(), steadyNowNs());
  if (!written) return writeFailed(written.error());
  return frame;
}

template <class SourceT>
void RecordingSource<SourceT>::doStop() {
  (void)inner_->stop();
}

template class RecordingSource<RangeSource>;
template class RecordingSource<PhotoSource>;

}  // namespace station
