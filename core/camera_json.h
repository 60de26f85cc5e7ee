#pragma once
// CameraModel <-> JSON (width, height, fx, fy, cx, cy, distortion [k1 k2 p1 p2 k3], world_from_camera as a
// row-major 4x4): the one format of calibration.json, device.json and the simulated booth's rig.json.

#include <nlohmann/json.hpp>

#include "core/camera.h"

namespace station {

nlohmann::json cameraToJson(const CameraModel& camera);
// Throws nlohmann::json::exception on missing or mistyped fields (callers turn that into an Error).
CameraModel cameraFromJson(const nlohmann::json& j);

}  // namespace station
