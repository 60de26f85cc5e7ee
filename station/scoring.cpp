#include "station/scoring.h"

#include <algorithm>
#include <cmath>

#include "core/raycast/ray_caster.h"

namespace station {

nlohmann::json SurfaceDistances::toJson(double tolerance) const {
  return {{"points", points},
          {"mean_mm", mean * 1000},
          {"rms_mm", rms * 1000},
          {"p95_mm", p95 * 1000},
          {"max_mm", max * 1000},
          {"tolerance_mm", tolerance * 1000},
          {"within_tolerance", withinTolerance}};
}

Result<std::vector<double>> pointDistances(const Mesh& from, const Mesh& to, double maxDistance) {
  STATION_ASSIGN_OR_RETURN(const RayCaster caster, RayCaster::build(to));
  std::vector<Eigen::Vector3f> points(from.positions.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    points[i] = from.positions[i].cast<float>();
  std::vector<ClosestPoint> closest(points.size());
  caster.closestPoints(points, static_cast<float>(maxDistance), closest);
  std::vector<double> d(points.size());
  for (std::size_t i = 0; i < d.size(); ++i)
    d[i] = closest[i].found() ? std::min<double>(closest[i].distance, maxDistance) : maxDistance;
  return d;
}

std::vector<std::uint8_t> exposedVertices(const Mesh& mesh, int rays, double reach, double minShare) {
  const std::size_t n = mesh.positions.size();
  std::vector<std::uint8_t> exposed(n, 1);
  auto caster = RayCaster::build(mesh);
  if (!caster || rays < 1) return exposed;
  const std::vector<Vec3f> normals = mesh.normals.size() == n ? mesh.normals : computeVertexNormals(mesh);
  // Directions over the upper hemisphere (z up), spread evenly (Fibonacci spiral, heights uniform).
  std::vector<Eigen::Vector3f> hemisphere;
  const double golden = 3.14159265358979323846 * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < rays; ++i) {
    const double z = 1.0 - (i + 0.5) / rays;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    hemisphere.emplace_back(static_cast<float>(r * std::cos(golden * i)),
                            static_cast<float>(r * std::sin(golden * i)), static_cast<float>(z));
  }
  std::vector<Ray> batch(n * rays);
  for (std::size_t v = 0; v < n; ++v) {
    const Eigen::Vector3f nz =
        normals[v].squaredNorm() > 0 ? Eigen::Vector3f(normals[v].normalized()) : Eigen::Vector3f::UnitY();
    const Eigen::Vector3f nx = nz.unitOrthogonal(), ny = nz.cross(nx);
    for (int i = 0; i < rays; ++i) {
      Ray& ray = batch[v * rays + i];
      ray.origin = mesh.positions[v].cast<float>();
      ray.direction = hemisphere[i].x() * nx + hemisphere[i].y() * ny + hemisphere[i].z() * nz;
      ray.tNear = 1e-4f;  // off the vertex's own triangles
      ray.tFar = static_cast<float>(reach);
    }
  }
  std::vector<std::uint8_t> blocked(batch.size(), 0);
  caster->occludedBatch(batch, blocked);
  for (std::size_t v = 0; v < n; ++v) {
    int open = 0;
    for (int i = 0; i < rays; ++i)
      open += blocked[v * rays + i] ? 0 : 1;
    exposed[v] = open >= minShare * rays ? 1 : 0;
  }
  return exposed;
}

SurfaceDistances summariseDistances(std::vector<double> d, double tolerance) {
  SurfaceDistances s;
  s.points = d.size();
  if (d.empty()) return s;
  double sum = 0, sum2 = 0;
  std::size_t within = 0;
  for (double x : d) {
    sum += x;
    sum2 += x * x;
    within += x <= tolerance;
  }
  s.mean = sum / d.size();
  s.rms = std::sqrt(sum2 / d.size());
  s.withinTolerance = double(within) / d.size();
  std::sort(d.begin(), d.end());
  s.p95 = d[std::min(d.size() - 1, static_cast<std::size_t>(0.95 * d.size()))];
  s.max = d.back();
  return s;
}

WeightedDistances areaWeightedDistances(const Mesh& mesh, const std::vector<double>& distances,
                                        std::span<const std::uint8_t> include) {
  WeightedDistances w;
  const std::size_t n = std::min(mesh.positions.size(), distances.size());
  std::vector<double> area(n, 0.0);
  for (const auto& t : mesh.triangles) {
    if (t[0] >= n || t[1] >= n || t[2] >= n) continue;
    const double a = (mesh.positions[t[1]] - mesh.positions[t[0]])
                         .cross(mesh.positions[t[2]] - mesh.positions[t[0]])
                         .norm() /
                     6.0;
    for (int k = 0; k < 3; ++k)
      area[t[k]] += a;
  }
  if (include.size() == n)
    for (std::size_t i = 0; i < n; ++i)
      if (!include[i]) area[i] = 0;
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) {
    order[i] = i;
    w.area += area[i];
    w.mean += area[i] * distances[i];
  }
  if (!(w.area > 0)) return WeightedDistances{};
  w.mean /= w.area;
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return distances[a] < distances[b]; });
  double cumulative = 0;
  for (std::size_t i : order) {
    cumulative += area[i];
    w.p95 = distances[i];
    if (cumulative >= 0.95 * w.area) break;
  }
  return w;
}

Result<SurfaceDistances> surfaceDistances(const Mesh& from, const Mesh& to, double tolerance,
                                          double maxDistance) {
  STATION_ASSIGN_OR_RETURN(std::vector<double> d, pointDistances(from, to, maxDistance));
  return summariseDistances(std::move(d), tolerance);
}

std::string_view bodyPartOfSegment(std::string_view segment) {
  auto has = [&](std::string_view part) { return segment.find(part) != std::string_view::npos; };
  if (segment == "skull") return "head";
  if (segment == "c2" || segment == "c4") return "neck";
  if (has("upperarm") || has("clavicle") || has("scapula")) return "upper_arm";
  if (has("forearm")) return "forearm";
  if (has("hand") || has("thumb") || has("index") || has("middle") || has("ring") || has("pinky"))
    return "hand";
  if (has("thigh")) return "thigh";
  if (has("calf")) return "calf";
  if (has("foot") || has("tarsal") || has("talus") || has("hindfoot") || has("midproximal") ||
      has("middistal"))
    return "foot";
  return "torso";
}

}  // namespace station
