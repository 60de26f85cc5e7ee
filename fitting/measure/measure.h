#pragma once
// Body measurements taken tape-measure style (convex perimeter of a plane section around the limb or
// torso), with ISO 8559-1 names. The same code measures the fitted avatar (its contour-grid skin in the
// capture pose, landmarks = its joint centres) and any mesh with joint positions (e.g. the truth body), so
// the two compare like for like. Definitions: fitting/measure/README.md.

#include <map>
#include <string>
#include <vector>

#include "core/mesh.h"
#include "core/result.h"
#include "fitting/avatar/avatar.h"
#include "fitting/body/generic_body.h"

namespace station::measure {

// One measurement.
struct Measurement {
  std::string key;      // stable key ("stature", "chest_girth", ...)
  std::string isoName;  // ISO 8559-1 name ("stature", "bust girth", ...)
  double value = 0;     // in `unit`
  std::string unit;     // "m"
};

// Joint centres by H-Anim name (world frame, metres). measureMesh needs skullbase, l/r_shoulder, l/r_elbow,
// l/r_wrist, l/r_hip, l/r_knee, l/r_ankle; HAnim 2.0 aliases are accepted.
using Landmarks = std::map<std::string, Vec3>;

// Tape-measure girth: the plane (point, normal) cuts the mesh; the connected piece of the section that
// encloses `point` (else the nearest piece within maxRadius) is wrapped by its convex hull, whose
// perimeter is returned (m). Errors: the plane misses the mesh near the point.
Result<double> convexGirth(const Mesh& mesh, const Vec3& point, const Vec3& normal, double maxRadius = 0.3);

// Crotch height: lowest mesh point above minHeight on the vertical line through (x, z) (m).
Result<double> crotchHeight(const Mesh& mesh, double x, double z, double minHeight);

// Every measurement of the list in README.md on any mesh (world frame, metres, +Y up, floor at the
// lowest point). Errors name the missing landmark or the girth that found no section.
Result<std::vector<Measurement>> measureMesh(const Mesh& mesh, const Landmarks& landmarks);

// The fitted avatar's measurements: its capture-pose skin and capture joint centres through measureMesh.
Result<std::vector<Measurement>> measureAvatar(const body::GenericBody& generic,
                                               const avatar::FittedBody& fitted);

// The measurements as a JSON object {key: {iso, value, unit}}.
std::string measurementsJson(const std::vector<Measurement>& measurements);

}  // namespace station::measure
