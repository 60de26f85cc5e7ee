#include <chrono>
#include <cstring>
#include <sstream>

#include "drivers/api/device.h"
#include "drivers/api/frame.h"
#include "drivers/api/mode.h"

namespace station {

const char* frameStatusName(FrameStatus status) {
  switch (status) {
    case FrameStatus::kOk:
      return "ok";
    case FrameStatus::kPartial:
      return "partial";
    case FrameStatus::kCorrupt:
      return "corrupt";
  }
  return "unknown";
}

std::int64_t steadyNowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

const char* deviceKindName(DeviceKind kind) {
  switch (kind) {
    case DeviceKind::kRange:
      return "range";
    case DeviceKind::kPhoto:
      return "photo";
  }
  return "unknown";
}

namespace {
// Bitwise so that NaN == NaN and -0 != +0: a round trip must reproduce the exact bits.
bool sameBits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}
}  // namespace

bool Calibration::operator==(const Calibration& other) const {
  const CameraModel& a = camera;
  const CameraModel& b = other.camera;
  if (a.width != b.width || a.height != b.height) return false;
  const double lhs[] = {a.fx, a.fy, a.cx, a.cy, a.k1, a.k2, a.p1, a.p2, a.k3, depthScaleMetres};
  const double rhs[] = {b.fx, b.fy, b.cx, b.cy, b.k1, b.k2, b.p1, b.p2, b.k3, other.depthScaleMetres};
  for (std::size_t i = 0; i < std::size(lhs); ++i) {
    if (!sameBits(lhs[i], rhs[i])) return false;
  }
  const Eigen::Matrix4d& ma = a.worldFromCamera.matrix();
  const Eigen::Matrix4d& mb = b.worldFromCamera.matrix();
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) {
      if (!sameBits(ma(r, c), mb(r, c))) return false;
    }
  }
  return true;
}

std::string toString(const RangeMode& mode) {
  std::ostringstream out;
  out << mode.width << "x" << mode.height << " @" << mode.fps << " fps, " << mode.minRangeM << "-"
      << mode.maxRangeM << " m";
  return out.str();
}

std::string toString(const PhotoMode& mode) {
  return std::to_string(mode.width) + "x" + std::to_string(mode.height);
}

const char* modeVerdictName(ModeVerdict verdict) {
  switch (verdict) {
    case ModeVerdict::kValid:
      return "valid";
    case ModeVerdict::kAdjusted:
      return "adjusted";
    case ModeVerdict::kInvalid:
      return "invalid";
  }
  return "unknown";
}

}  // namespace station
