// libFuzzer target: parsing a recording and replaying it must never crash, hang or over-allocate.
#include <cstddef>
#include <cstdint>
#include <string>

#include "drivers/record/recording_file.h"
#include "drivers/record/replay_source.h"

namespace {

template <class SourceT>
void replayAll(station::Recording recording) {
  auto source = station::ReplaySource<SourceT>::fromRecording(std::move(recording));
  if (!source) return;
  SourceT& s = **source;
  auto mode = (*source)->recordedMode();
  if (!s.configure(mode) || !s.start()) return;
  // Bounded: every read consumes an item or ends the run; a stop/start enters the next run.
  for (int i = 0; i < 256; ++i) {
    auto frame = s.read(0);
    if (frame) continue;
    const auto code = frame.error().code();
    if (code == station::ErrorCode::kTimeout) continue;
    if (code == station::ErrorCode::kEndOfStream) {
      (void)s.stop();
      if (!s.start()) break;
      continue;
    }
    (void)s.stop();
    if (!s.configure(mode) || !s.start()) break;
  }
  (void)s.stop();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  station::RecordingLimits limits;
  limits.maxWidth = 1024;
  limits.maxHeight = 1024;
  limits.maxPixels = 1 << 18;
  auto recording =
      station::Recording::parse(std::string(reinterpret_cast<const char*>(data), size), "fuzz.srec", limits);
  if (!recording) return 0;
  for (const auto& item : recording->items()) {
    if (const auto* frame = std::get_if<station::RecordingFrame>(&item)) {
      if (recording->info().kind == station::DeviceKind::kRange)
        (void)recording->decodeRange(*frame);
      else
        (void)recording->decodePhoto(*frame);
    }
  }
  if (recording->info().kind == station::DeviceKind::kRange)
    replayAll<station::RangeSource>(std::move(*recording));
  else
    replayAll<station::PhotoSource>(std::move(*recording));
  return 0;
}
