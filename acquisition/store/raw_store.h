#pragma once
// The raw part of a session (raw/<device>/): every frame and photo as captured, losslessly (16-bit PNG
// depth in the device's units, 8-bit RGB PNG photos), and device.json with the device's identity,
// calibration, per-frame headers and how the capture of that device ended. device.json is written last,
// atomically: a device folder without it is an unfinished capture and is redone on resume.

#include <filesystem>
#include <string>
#include <vector>

#include "core/image.h"
#include "core/result.h"
#include "drivers/api/device.h"
#include "drivers/api/frame.h"

namespace station::acquisition {

// One stored frame: its header and file (relative to the device folder).
struct RawFrameEntry {
  std::string file;  // e.g. frame_0000.png
  std::uint64_t sequence = 0;
  std::int64_t sensorTimeNs = 0;
  std::int64_t hostTimeNs = 0;
  FrameStatus status = FrameStatus::kOk;
  bool plate = false;  // an empty-booth background frame (cameras)
};

// What device.json holds.
struct RawDevice {
  DeviceInfo info;
  Calibration calibration;
  std::vector<RawFrameEntry> frames;  // in capture order (plates first)
  bool failed = false;                // the device stayed dead; `error` says why
  std::string error;
  int retries = 0;                    // transient errors recovered during the capture
  std::vector<std::string> warnings;  // adjusted modes, dropped corrupt frames, ...
  std::filesystem::path dir;          // set by loadRawCapture

  // The first empty-booth frame, or nullptr when the camera took none.
  const RawFrameEntry* firstPlate() const;
  // The last frame with the visitor (the photo a camera contributes), or nullptr when there is none.
  const RawFrameEntry* lastShot() const;
};

// Calibration <-> JSON text (camera intrinsics, distortion, world_from_camera 4x4, depth_scale_m).
std::string calibrationToJson(const Calibration& calibration);
Result<Calibration> calibrationFromJson(const std::string& text, const std::string& name);

// Writes raw/<id>/device.json atomically (the device's capture is complete when it exists).
Status writeRawDevice(const std::filesystem::path& rawDir, const RawDevice& device);
// Reads one device.json; errors name the file.
Result<RawDevice> readRawDevice(const std::filesystem::path& deviceJson);
// Every completed device of a session's raw folder, sorted by id. Folders without device.json are skipped.
Result<std::vector<RawDevice>> loadRawCapture(const std::filesystem::path& rawDir);

// Frame pixels of a stored entry.
Result<DepthImage> readRawDepth(const RawDevice& device, const RawFrameEntry& entry);
Result<ImageRgb8> readRawPhoto(const RawDevice& device, const RawFrameEntry& entry);

}  // namespace station::acquisition
