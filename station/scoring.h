#pragma once
// Scores against the simulated booth's ground truth: distances from one surface to another (closest points
// with the ray caster), as mean / RMS / p95 / max and the share within a tolerance.

#include <nlohmann/json.hpp>

#include "core/mesh.h"
#include "core/result.h"

namespace station {

struct SurfaceDistances {
  std::size_t points = 0;                      // vertices measured
  double mean = 0, rms = 0, p95 = 0, max = 0;  // metres
  double withinTolerance = 0;                  // share of the vertices closer than the tolerance
  nlohmann::json toJson(double tolerance) const;
};

// Distances from every vertex of `from` to the surface `to` (searched up to maxDistance; farther counts as
// maxDistance). Errors when `to` has no triangles.
Result<SurfaceDistances> surfaceDistances(const Mesh& from, const Mesh& to, double tolerance,
                                          double maxDistance = 0.2);

}  // namespace station
