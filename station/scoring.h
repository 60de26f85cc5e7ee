#pragma once
// Scores against the simulated booth's ground truth: distances from one surface to another (closest points
// with the ray caster), as mean / RMS / p95 / max and the share within a tolerance.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <span>
#include <string_view>
#include <vector>

#include "core/mesh.h"
#include "core/result.h"

namespace station {

struct SurfaceDistances {
  std::size_t points = 0;                      // vertices measured
  double mean = 0, rms = 0, p95 = 0, max = 0;  // metres
  double withinTolerance = 0;                  // share of the vertices closer than the tolerance
  nlohmann::json toJson(double tolerance) const;
};

// Distance of every vertex of `from` to the surface `to` (m; searched up to maxDistance, farther counts as
// maxDistance). Errors when `to` has no triangles.
Result<std::vector<double>> pointDistances(const Mesh& from, const Mesh& to, double maxDistance = 0.2);

// The statistics of a set of distances (m).
SurfaceDistances summariseDistances(std::vector<double> distances, double tolerance);

// The same statistics with each distance weighted by its vertex's share of the surface (a third of the area
// of every triangle around it), so they describe the surface, not how densely each part is meshed (the
// MakeHuman hands hold 20% of its vertices on 2% of its area). `distances` are per vertex of `mesh`.
struct WeightedDistances {
  double mean = 0, p95 = 0;  // metres
  double area = 0;           // square metres measured
};
// `include` (empty or one flag per vertex) leaves out the vertices flagged 0.
WeightedDistances areaWeightedDistances(const Mesh& mesh, const std::vector<double>& distances,
                                        std::span<const std::uint8_t> include = {});

// Per vertex of `mesh`: 1 when the vertex lies on the outer surface, 0 inside a cavity no line of sight
// reaches (the MakeHuman body's mouth and eye sockets: it has no eyes or teeth). A vertex is exposed when at
// least minShare of `rays` directions spread over its normal's hemisphere leave the mesh without hitting it
// within `reach` metres (an armpit or the skin between the fingers still sees out).
std::vector<std::uint8_t> exposedVertices(const Mesh& mesh, int rays = 48, double reach = 0.12,
                                          double minShare = 0.15);

// Distances from every vertex of `from` to the surface `to`: pointDistances summarised.
Result<SurfaceDistances> surfaceDistances(const Mesh& from, const Mesh& to, double tolerance,
                                          double maxDistance = 0.2);

// The body part (head, neck, torso, upper_arm, forearm, hand, thigh, calf, foot) an H-Anim 1.1 segment
// belongs to, for error breakdowns.
std::string_view bodyPartOfSegment(std::string_view segment);

}  // namespace station
