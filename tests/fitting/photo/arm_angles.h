#pragma once
// Arm angles of a skeleton given as named joint centres (H-Anim names, world frame): the angles the
// posture tests and the bench compare between the photo-cloned skeleton and the sim's true joints.

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <string>

#include "core/mesh.h"

namespace station::photo::testing {

// Shoulder abduction and elbow flexion of one arm, degrees.
struct ArmAngles {
  double abductionDeg = 0;  // upper arm (shoulder -> elbow) from straight down, in the front (x, y) plane
  double flexionDeg = 0;    // angle between the upper arm and the forearm (elbow -> wrist), 3D
};

// The angles of the visitor's left (side = +1, "l_") or right (side = -1, "r_") arm; nullopt when a joint
// is missing.
inline std::optional<ArmAngles> armAngles(const std::map<std::string, Vec3>& joints, int side) {
  const std::string p = side > 0 ? "l_" : "r_";
  auto s = joints.find(p + "shoulder"), e = joints.find(p + "elbow"), w = joints.find(p + "wrist");
  if (s == joints.end() || e == joints.end() || w == joints.end()) return std::nullopt;
  const Vec3 upper = e->second - s->second, fore = w->second - e->second;
  ArmAngles a;
  a.abductionDeg = std::atan2(side * upper.x(), -upper.y()) * 180.0 / M_PI;
  const double c = upper.normalized().dot(fore.normalized());
  a.flexionDeg = std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / M_PI;
  return a;
}

}  // namespace station::photo::testing
