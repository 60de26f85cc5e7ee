#include "sim/rig.h"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <set>

namespace station::sim {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

PhotoCamera makePhoto(const std::string& name, int width, int height, double verticalFovDeg,
                      const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const double aspect = static_cast<double>(width) / height;
  const double hfov = 2.0 * std::atan(std::tan(0.5 * verticalFovDeg * kDegToRad) * aspect) / kDegToRad;
  PhotoCamera p;
  p.name = name;
  p.camera = CameraModel::fromFov(width, height, hfov);
  p.camera.lookAt(eye, target);
  return p;
}

// A point on the circle of radius r at azimuth a (0 = in front of the visitor, +Z; 90 = the visitor's left,
// +X).
Eigen::Vector3d around(double azimuthDeg, double r, double y) {
  const double a = azimuthDeg * kDegToRad;
  return {r * std::sin(a), y, r * std::cos(a)};
}

}  // namespace

const char* rigPresetName(RigPreset preset) {
  switch (preset) {
    case RigPreset::kNone:
      return "none";
    case RigPreset::kTowers4x2:
      return "towers4x2";
    case RigPreset::kTowers8x2:
      return "towers8x2";
    case RigPreset::kTurntable:
      return "turntable";
  }
  return "unknown";
}

Result<RigPreset> parseRigPreset(const std::string& name) {
  for (RigPreset p :
       {RigPreset::kNone, RigPreset::kTowers4x2, RigPreset::kTowers8x2, RigPreset::kTurntable}) {
    if (name == rigPresetName(p)) return p;
  }
  return Error(ErrorCode::kInvalidArgument, "sim.rig.preset: unknown preset '" + name +
                                                "'; allowed: none, towers4x2, towers8x2, turntable");
}

RangeHead makeHead(const std::string& name, const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                   int width, int height, double horizontalFovDeg, double minRange, double maxRange) {
  RangeHead head;
  head.name = name;
  head.camera = CameraModel::fromFov(width, height, horizontalFovDeg);
  head.camera.lookAt(eye, target);
  head.minRangeMetres = minRange;
  head.maxRangeMetres = maxRange;
  return head;
}

Result<Rig> makeRig(const RigOptions& o) {
  if (!(o.horizontalFovDeg > 0 && o.horizontalFovDeg < 170) || o.width <= 0 || o.height <= 0) {
    return Error(ErrorCode::kInvalidArgument,
                 "sim.rig: range heads need width, height > 0 and 0 < hfov < 170");
  }
  if (!(o.minRangeMetres >= 0 && o.maxRangeMetres > o.minRangeMetres)) {
    return Error(ErrorCode::kInvalidArgument, "sim.rig.min_range / max_range: need 0 <= min < max");
  }
  Rig rig;
  rig.backdrop = o.backdrop;
  auto addTower = [&](const std::string& prefix, double azimuth) {
    const char* level[] = {"low", "high", "top", "h3", "h4", "h5"};
    for (std::size_t k = 0; k < o.headHeightsMetres.size(); ++k) {
      const double y = o.headHeightsMetres[k];
      const std::string name = prefix + "_" + (k < 6 ? level[k] : std::to_string(k));
      // Each head looks at the booth axis at its own height, so the towers' views stack up the body.
      rig.heads.push_back(makeHead(name, around(azimuth, o.towerRadiusMetres, y), {0.0, y * 0.95, 0.0},
                                   o.width, o.height, o.horizontalFovDeg, o.minRangeMetres,
                                   o.maxRangeMetres));
    }
  };
  switch (o.preset) {
    case RigPreset::kNone:
      break;
    case RigPreset::kTowers4x2:
      for (int t = 0; t < 4; ++t)
        addTower("t" + std::to_string(t), 45.0 + 90.0 * t);
      break;
    case RigPreset::kTowers8x2:
      for (int t = 0; t < 8; ++t)
        addTower("t" + std::to_string(t), 45.0 * t);
      break;
    case RigPreset::kTurntable: {
      if (o.turntableSteps < 1 || o.turntableSteps > 360) {
        return Error(ErrorCode::kInvalidArgument, "sim.rig.turntable_steps must be in [1, 360]");
      }
      // The visitor turns by 360/K per step in front of one tower; in the visitor's frame the tower turns the
      // other way, which is how the steps are placed here (step k = the tower at azimuth -k * 360 / K).
      for (int k = 0; k < o.turntableSteps; ++k) {
        char prefix[32];
        std::snprintf(prefix, sizeof prefix, "tt%03d", k);
        addTower(prefix, -360.0 * k / o.turntableSteps);
      }
      break;
    }
  }
  for (const RangeHead& h : o.extraHeads)
    rig.heads.push_back(h);
  if (rig.heads.empty()) {
    return Error(ErrorCode::kInvalidArgument, "sim.rig: the rig has no range heads (preset '" +
                                                  std::string(rigPresetName(o.preset)) +
                                                  "' and no sim.rig.heads): choose a preset or list heads");
  }
  if (o.photos) {
    constexpr double kBelowFloor = 0.10, kAboveHead = 0.05;
    const double span = o.bodyHeightMetres + kBelowFloor + kAboveHead;
    const double bodyFov = 2.0 * std::atan(0.5 * span / o.photoDistanceMetres) / kDegToRad;
    const double y = o.bodyHeightMetres + kAboveHead - 0.5 * span;
    const Eigen::Vector3d aim(0.0, y, 0.0);
    rig.photos.push_back(makePhoto("body_front", o.photoWidth, o.photoHeight, bodyFov,
                                   around(0, o.photoDistanceMetres, y), aim));
    rig.photos.push_back(makePhoto("body_left", o.photoWidth, o.photoHeight, bodyFov,
                                   around(90, o.photoDistanceMetres, y), aim));
    rig.photos.push_back(makePhoto("body_right", o.photoWidth, o.photoHeight, bodyFov,
                                   around(-90, o.photoDistanceMetres, y), aim));
    rig.photos.push_back(makePhoto("body_back", o.photoWidth, o.photoHeight, bodyFov,
                                   around(180, o.photoDistanceMetres, y), aim));
    const double faceDistance = 1.2;
    const double faceFov = 2.0 * std::atan(0.5 * 0.36 / faceDistance) / kDegToRad;
    const Eigen::Vector3d face(0.0, o.faceHeightMetres, 0.0);
    rig.photos.push_back(makePhoto("face_front", o.photoWidth, o.photoHeight, faceFov,
                                   around(0, faceDistance, o.faceHeightMetres), face));
    rig.photos.push_back(makePhoto("face_side", o.photoWidth, o.photoHeight, faceFov,
                                   around(90, faceDistance, o.faceHeightMetres), face));
  }
  std::set<std::string> names;
  for (const RangeHead& h : rig.heads) {
    if (!names.insert(h.name).second) {
      return Error(ErrorCode::kInvalidArgument, "sim.rig.heads: the name '" + h.name + "' is used twice");
    }
    if (Status s = h.camera.validate(); !s) return s.error().withContext("sim.rig head '" + h.name + "'");
    if (!(h.minRangeMetres >= 0 && h.maxRangeMetres > h.minRangeMetres)) {
      return Error(ErrorCode::kInvalidArgument,
                   "sim.rig head '" + h.name + "': need 0 <= min_range < max_range");
    }
  }
  for (const PhotoCamera& p : rig.photos) {
    if (!names.insert(p.name).second) {
      return Error(ErrorCode::kInvalidArgument, "sim.rig: the name '" + p.name + "' is used twice");
    }
  }
  return rig;
}

Status checkRigSeesBody(const Rig& rig, const Mesh& body) {
  const std::size_t stride = std::max<std::size_t>(1, body.vertexCount() / 4000);
  auto sees = [&](const CameraModel& camera, double minRange, double maxRange) {
    const Eigen::Isometry3d cameraFromWorld = camera.worldFromCamera.inverse();
    for (std::size_t v = 0; v < body.vertexCount(); v += stride) {
      const Eigen::Vector3d pc = cameraFromWorld * body.positions[v];
      const double range = pc.norm();
      if (pc.z() <= 0 || range < minRange || range > maxRange) continue;
      auto px = camera.projectCamera(pc);
      if (px && px->x() >= 0 && px->y() >= 0 && px->x() < camera.width && px->y() < camera.height)
        return true;
    }
    return false;
  };
  for (const RangeHead& h : rig.heads) {
    if (!sees(h.camera, h.minRangeMetres, h.maxRangeMetres)) {
      return Error(
          ErrorCode::kInvalidArgument,
          "sim.rig head '" + h.name +
              "' sees nothing of the body within its range: check its position, target and min/max range");
    }
  }
  for (const PhotoCamera& p : rig.photos) {
    if (!sees(p.camera, 0.0, 1e9)) {
      return Error(
          ErrorCode::kInvalidArgument,
          "sim.rig photo camera '" + p.name + "' sees nothing of the body: check its position and target");
    }
  }
  return ok();
}

}  // namespace station::sim
