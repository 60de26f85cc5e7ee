#pragma once
// Body measurements taken tape-measure style (convex perimeter of a plane section around the limb or
// torso), with ISO 8559-1 names. The same code measures the fitted avatar (its contour-grid skin in the
// capture pose, landmarks = its joint centres) and any mesh with joint positions (e.g. the truth body), so
// the two compare like for like. Definitions: fitting/measure/README.md.

#include <functional>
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

// A measurement the surface did not give: its key and why (which section or landmark was not found).
struct Missing {
  std::string key;
  std::string reason;
};

// Joint centres by H-Anim name (world frame, metres). measureMesh needs skullbase, l/r_shoulder, l/r_elbow,
// l/r_wrist, l/r_hip, l/r_knee, l/r_ankle; HAnim 2.0 aliases are accepted.
using Landmarks = std::map<std::string, Vec3>;

// Tape-measure girth: the plane (point, normal) cuts the mesh; the connected piece of the section that
// encloses `point` (else, unless `enclosingOnly`, the nearest piece within maxRadius) is wrapped by its
// convex hull, whose perimeter is returned (m). Errors: the plane misses the mesh near the point (or no
// piece encloses it).
Result<double> convexGirth(const Mesh& mesh, const Vec3& point, const Vec3& normal, double maxRadius = 0.3,
                           bool enclosingOnly = false);

// Crotch height (m): the saddle point of the trunk's underside between the legs. Along the body (z) the
// crotch is the low point: the lowest surface point above minHeight on vertical lines through (x', z') for
// z' within `depth` of z (5 mm steps), minimised over z'. Across it (x) the crotch is the high point (the
// gap between the thighs narrows to it): from x' = x the search climbs in 1 mm steps, up to `width` either
// way, while that low point rises (by less than 5 mm a step: a larger jump leaves the gap). Only the search
// start comes from (x, z); the saddle itself is found on the surface.
Result<double> crotchHeight(const Mesh& mesh, double x, double z, double minHeight, double depth = 0.15,
                            double width = 0.02);

// The saddle crotchHeight finds, on any surface: `lowest(x', z')` is the lowest surface point above the
// search's floor on the vertical line through (x', z') (infinity when none), e.g. a ray cast up from the
// floor through a scan. Returns the saddle's height and where it is (x', z'). Errors: no surface on the start
// line.
struct CrotchSaddle {
  double height = 0, x = 0, z = 0;  // m
};
Result<CrotchSaddle> crotchSaddle(const std::function<double(double, double)>& lowest, double x, double z,
                                  double depth = 0.15, double width = 0.02);
// crotchHeight's saddle with its place, on a mesh.
Result<CrotchSaddle> crotchSaddle(const Mesh& mesh, double x, double z, double minHeight, double depth = 0.15,
                                  double width = 0.02);

// Largest distance (m) the mesh's lowest point may lie from the floor given to measureMesh: the avatar's
// soles sink up to ~2 cm below the booth floor; a mesh 20 cm off is not standing on it (another frame).
inline constexpr double kFloorTolerance = 0.2;

// Every measurement of the list in README.md on any mesh (world frame, metres, +Y up). Heights are taken
// from the standing surface y = floorY (the booth floor, y = 0 in the world frame; for a scan in another
// frame pass the height of the surface it stands on). Errors name the missing landmark or a floor more than
// kFloorTolerance from the mesh's lowest point. A measurement the surface does not give (a girth whose plane
// finds no section, no crotch between the legs) is left out and listed in `missing` with its reason, so one
// odd limb never costs the rest; without `missing` it is an error naming that measurement.
Result<std::vector<Measurement>> measureMesh(const Mesh& mesh, const Landmarks& landmarks,
                                             double floorY = 0.0, std::vector<Missing>* missing = nullptr);

// The fitted avatar's measurements: its capture-pose skin and capture joint centres through measureMesh,
// heights from the booth floor y = 0 (world frame); `missing` as for measureMesh.
Result<std::vector<Measurement>> measureAvatar(const body::GenericBody& generic,
                                               const avatar::FittedBody& fitted,
                                               std::vector<Missing>* missing = nullptr);

// The measurements as a JSON object {key: {iso, value, unit}}.
std::string measurementsJson(const std::vector<Measurement>& measurements);

}  // namespace station::measure
