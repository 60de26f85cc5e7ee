#pragma once
// Who a source is (DeviceInfo) and how its pixels map to the world (Calibration).

#include <string>

#include "core/camera.h"

namespace station {

// Which interface a device implements.
enum class DeviceKind : std::uint8_t {
  kRange = 0,  // RangeSource: depth images
  kPhoto = 1,  // PhotoSource: colour images
};

// Short stable name ("range", "photo"), the same words as the config key capture.devices[].kind.
const char* deviceKindName(DeviceKind kind);

// Identity of one device, as configured and as the device reports it.
struct DeviceInfo {
  std::string id;        // station-wide unique name from the config (capture.devices[].id), e.g. "head_front"
  std::string driver;    // registry name of the driver that built it ("sim", "replay", "v4l2", ...)
  std::string model;     // device model as reported ("" when unknown)
  std::string serial;    // serial number as reported ("" when unknown)
  std::string firmware;  // firmware version as reported ("" when unknown)
  DeviceKind kind = DeviceKind::kRange;  // range head or camera
  bool operator==(const DeviceInfo&) const = default;
};

// Intrinsics, pose and depth scale of a configured source; its size is the configured mode's size.
struct Calibration {
  CameraModel camera;               // intrinsics + distortion; camera.worldFromCamera is worldFromSensor
  double depthScaleMetres = 0.001;  // metres per depth unit (range heads; 0.001 = millimetres), > 0

  // The sensor's pose in the world (H-Anim frame): sensor coordinates -> world coordinates, metres.
  const Eigen::Isometry3d& worldFromSensor() const { return camera.worldFromCamera; }
  // Exact comparison of every field (bit-for-bit doubles), for round-trip checks.
  bool operator==(const Calibration& other) const;
};

}  // namespace station
