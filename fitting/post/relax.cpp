// Crowded skin evened out along the surface (see post_internal.h relaxCrowding).
#include <algorithm>
#include <limits>

#include "core/raycast/ray_caster.h"
#include "fitting/post/post_internal.h"

namespace station::post::detail {
namespace {

constexpr int kIterations = 10;    // tangential umbrella steps
constexpr double kWeight = 0.5;    // fraction of the step taken each time
constexpr int kRevertPasses = 12;  // passes putting back the moves that turn a default-pose triangle over

// Smallest altitude of a triangle: twice its area over its longest edge (0 for a degenerate one).
double altitude(const std::vector<Vec3>& p, const Tri& t) {
  const Vec3& a = p[t[0]];
  const Vec3& b = p[t[1]];
  const Vec3& c = p[t[2]];
  const double longest = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
  return longest > 0 ? (b - a).cross(c - a).norm() / longest : 0.0;
}

}  // namespace

Status relaxCrowding(const body::GenericBody& generic, const PostOptions& options,
                     const avatar::FittedBody& fitted, std::vector<Vec3>& positions, PostReport& report) {
  const std::vector<Tri>& tris = generic.skin.triangles;
  const std::size_t n = positions.size();
  const auto nb = refine::vertexNeighbours(n, tris);
  auto crowdedTriangles = [&](const std::vector<Vec3>& p) {
    std::vector<std::uint32_t> out;
    for (std::size_t t = 0; t < tris.size(); ++t)
      if (altitude(p, tris[t]) < options.crowdedAltitude &&
          altitude(generic.skin.positions, tris[t]) > 2 * options.crowdedAltitude)
        out.push_back(static_cast<std::uint32_t>(t));
    return out;
  };
  const std::vector<std::uint32_t> crowded = crowdedTriangles(positions);
  report.crowdedBefore = crowded.size();
  report.crowdedAfter = crowded.size();
  if (crowded.empty()) return {};
  std::vector<std::uint8_t> movable(n, 0);  // the crowded triangles' corners and their neighbours
  for (std::uint32_t t : crowded)
    for (int k = 0; k < 3; ++k) {
      movable[tris[t][k]] = 1;
      for (std::uint32_t u : nb[tris[t][k]])
        movable[u] = 1;
    }
  const std::vector<Vec3> before = positions;
  std::vector<Vec3> trial = positions;
  // Each step ends back on the skin as it was (its closest point), so sliding never leaves the surface.
  Mesh surface;
  surface.positions = before;
  surface.triangles = tris;
  STATION_ASSIGN_OR_RETURN(const RayCaster caster, RayCaster::build(surface));
  std::vector<std::uint32_t> movableList;
  for (std::size_t v = 0; v < n; ++v)
    if (movable[v] && !nb[v].empty()) movableList.push_back(static_cast<std::uint32_t>(v));
  std::vector<Vec3f> points(movableList.size());
  std::vector<ClosestPoint> onSurface(movableList.size());
  for (int it = 0; it < kIterations; ++it) {
    const std::vector<Vec3f> normals = skinNormals(generic, trial);
    std::vector<Vec3> next = trial;
    for (std::uint32_t v : movableList) {
      Vec3 centroid = Vec3::Zero();
      for (std::uint32_t u : nb[v])
        centroid += trial[u];
      Vec3 step = kWeight * (centroid / static_cast<double>(nb[v].size()) - trial[v]);
      const Vec3 normal = normals[v].cast<double>();
      next[v] = trial[v] + step - step.dot(normal) * normal;  // along the surface only
    }
    for (std::size_t i = 0; i < movableList.size(); ++i)
      points[i] = next[movableList[i]].cast<float>();
    caster.closestPoints(points, std::numeric_limits<float>::infinity(), onSurface);
    for (std::size_t i = 0; i < movableList.size(); ++i)
      if (onSurface[i].found()) next[movableList[i]] = onSurface[i].point.cast<double>();
    trial.swap(next);
  }
  // No default-pose triangle may turn over for it: the moved corners of one that does, and their
  // neighbours, go back.
  STATION_ASSIGN_OR_RETURN(const std::vector<Vec3> restBefore,
                           avatar::restFromCapture(generic, fitted, before));
  const std::vector<std::uint8_t> turnedBefore = turnedTriangles(tris, generic.skin.positions, restBefore);
  for (int pass = 0; pass < kRevertPasses; ++pass) {
    STATION_ASSIGN_OR_RETURN(const std::vector<Vec3> rest, avatar::restFromCapture(generic, fitted, trial));
    const std::vector<std::uint8_t> turned = turnedTriangles(tris, generic.skin.positions, rest);
    bool reverted = false;
    for (std::size_t t = 0; t < tris.size(); ++t) {
      if (!turned[t] || turnedBefore[t]) continue;
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t v = tris[t][k];
        for (std::uint32_t u : nb[v]) {
          reverted = reverted || trial[u] != before[u];
          trial[u] = before[u];
        }
        reverted = reverted || trial[v] != before[v];
        trial[v] = before[v];
      }
    }
    if (!reverted) break;
    if (pass == kRevertPasses - 1) trial = before;  // still turning: nothing moves
  }
  std::size_t relaxed = 0;
  for (std::size_t v = 0; v < n; ++v)
    relaxed += trial[v] != before[v] ? 1 : 0;
  report.crowdedVerticesRelaxed = relaxed;
  positions.swap(trial);
  report.crowdedAfter = crowdedTriangles(positions).size();
  return {};
}

}  // namespace station::post::detail
