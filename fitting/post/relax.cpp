// Crowded skin evened out along the surface (see post_internal.h relaxCrowding).
#include <limits>

#include "core/raycast/ray_caster.h"
#include "fitting/post/post_internal.h"
#include "fitting/refine/undo_folds.h"

namespace station::post::detail {
namespace {

constexpr int kIterations = 10;  // tangential umbrella steps
constexpr double kWeight = 0.5;  // fraction of the step taken each time
constexpr int kUndoRounds = 11;  // rounds undoing the moves around a turned default-pose triangle

}  // namespace

Status relaxCrowding(const body::GenericBody& generic, const PostOptions& options,
                     const avatar::FittedBody& fitted, std::vector<Vec3>& positions, PostReport& report) {
  const std::vector<Tri>& tris = generic.skin.triangles;
  const std::size_t n = positions.size();
  const auto nb = refine::vertexNeighbours(n, tris);
  auto crowdedTriangles = [&](const std::vector<Vec3>& p) {
    std::vector<std::uint32_t> out;
    for (std::size_t t = 0; t < tris.size(); ++t)
      if (triangleAltitude(p, tris[t]) < options.crowdedAltitude &&
          triangleAltitude(generic.skin.positions, tris[t]) > 2 * options.crowdedAltitude)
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
  // No default-pose triangle may turn over for it: the moves of the corners of one that does, and of their
  // neighbours, are undone (every move, when that does not end it).
  STATION_ASSIGN_OR_RETURN(const std::vector<Vec3> restBefore,
                           avatar::restFromCapture(generic, fitted, before));
  const std::vector<std::uint8_t> turnedBefore = turnedTriangles(tris, generic.skin.positions, restBefore);
  auto newTurns = [&](const std::vector<Vec3>& p) -> Result<std::vector<std::uint32_t>> {
    STATION_ASSIGN_OR_RETURN(const std::vector<Vec3> rest, avatar::restFromCapture(generic, fitted, p));
    const std::vector<std::uint8_t> turned = turnedTriangles(tris, generic.skin.positions, rest);
    std::vector<std::uint32_t> out;
    for (std::size_t t = 0; t < tris.size(); ++t)
      if (turned[t] && !turnedBefore[t]) out.push_back(static_cast<std::uint32_t>(t));
    return out;
  };
  std::vector<std::uint8_t> moved(n, 0);
  for (std::size_t v = 0; v < n; ++v)
    moved[v] = trial[v] != before[v] ? 1 : 0;
  STATION_TRY(refine::detail::undoMovesAroundFolds(tris, nb, newTurns, before, trial, moved, kUndoRounds));
  std::size_t relaxed = 0;
  for (std::size_t v = 0; v < n; ++v)
    relaxed += trial[v] != before[v] ? 1 : 0;
  report.crowdedVerticesRelaxed = relaxed;
  positions.swap(trial);
  report.crowdedAfter = crowdedTriangles(positions).size();
  return {};
}

}  // namespace station::post::detail
