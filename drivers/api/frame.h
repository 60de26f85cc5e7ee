#pragma once
// Frames: what a source delivers, as plain values (header + image), with the host clock they are stamped by.

#include <cstdint>
#include <string>

#include "core/image.h"

namespace station {

// How trustworthy a frame's pixels are.
enum class FrameStatus : std::uint8_t {
  kOk = 0,       // complete and valid
  kPartial = 1,  // right size, but some pixels are missing or stale (e.g. a short transfer padded with 0)
  kCorrupt = 2,  // the device reported damage; pixels must not be used (the image may be empty)
};

// Short stable name ("ok", "partial", "corrupt") for logs and files.
const char* frameStatusName(FrameStatus status);

// What every frame carries besides its pixels.
struct FrameHeader {
  std::string deviceId;           // DeviceInfo::id of the source that produced it
  std::uint64_t sequence = 0;     // strictly increasing within one start..stop run; gaps = dropped frames
  std::int64_t sensorTimeNs = 0;  // device clock at exposure, ns; strictly increasing within a run
  std::int64_t hostTimeNs = 0;  // host steady clock when the frame arrived, ns (steadyNowNs); non-decreasing
  FrameStatus status = FrameStatus::kOk;  // pixel trust
  bool operator==(const FrameHeader&) const = default;
};

// One depth image from a range head.
struct RangeFrame : FrameHeader {
  DepthImage depth;  // uint16 millimetres (times Calibration::depthScaleMetres), 0 = no return; mode size
  bool operator==(const RangeFrame&) const = default;
};

// One colour image from a camera.
struct PhotoFrame : FrameHeader {
  ImageRgb8 rgb;  // 8-bit RGB, 3 channels; mode size
  bool operator==(const PhotoFrame&) const = default;
};

// The host steady clock in nanoseconds (the clock of FrameHeader::hostTimeNs).
std::int64_t steadyNowNs();

}  // namespace station
