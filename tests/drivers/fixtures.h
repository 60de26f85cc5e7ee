#pragma once
// Test data made in the tests: synthetic frames and recordings written with the real RecordingWriter.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "core/result.h"
#include "drivers/api/device.h"
#include "drivers/api/frame.h"
#include "drivers/api/mode.h"
#include "drivers/record/recording_file.h"

namespace station::testing {

// Small modes so tests stay fast.
RangeMode smallRangeMode();  // 32x24 @ 30 fps, 0.3-4 m
PhotoMode smallPhotoMode();  // 24x16

// A distorted camera of the given size, looking at the origin from 2 m in front.
Calibration testCalibration(int width, int height, double depthScaleMetres = 0.001);
DeviceInfo testInfo(const std::string& id, DeviceKind kind);

// Frames with a deterministic pattern per sequence (depth with holes of 0; RGB gradients).
std::vector<RangeFrame> makeRangeFrames(const std::string& id, const RangeMode& mode, int count,
                                        std::uint64_t firstSequence = 1, std::int64_t startNs = 1'000'000'000,
                                        std::int64_t periodNs = 33'000'000);
std::vector<PhotoFrame> makePhotoFrames(const std::string& id, const PhotoMode& mode, int count,
                                        std::uint64_t firstSequence = 1, std::int64_t startNs = 1'000'000'000,
                                        std::int64_t periodNs = 33'000'000);

// What a generated recording holds after its Config and Start records.
template <class FrameT>
struct RecordingScript {
  RecordingScript() = default;
  RecordingScript(std::vector<FrameT> f, std::vector<Error> events = {}, std::vector<FrameT> after = {})
      : frames(std::move(f)), afterFrames(std::move(events)), afterEvents(std::move(after)) {}
  std::vector<FrameT> frames;       // in order
  std::vector<Error> afterFrames;   // events recorded after the frames (Timeout, Disconnected, ...)
  std::vector<FrameT> afterEvents;  // frames recorded after the events
};

// Writes Config(mode, calibration), Start, the script, End to path with the real writer.
Status writeRecording(const std::filesystem::path& path, const DeviceInfo& info, const RangeMode& mode,
                      const RecordingScript<RangeFrame>& script, const RecordingWriterOptions& options = {});
Status writeRecording(const std::filesystem::path& path, const DeviceInfo& info, const PhotoMode& mode,
                      const RecordingScript<PhotoFrame>& script, const RecordingWriterOptions& options = {});

// Whole-file helpers for corrupting recordings.
std::string slurp(const std::filesystem::path& path);
void spit(const std::filesystem::path& path, const std::string& bytes);

}  // namespace station::testing
