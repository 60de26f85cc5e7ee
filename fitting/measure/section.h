#pragma once
// Plane sections of a triangle mesh: segments in plane coordinates grouped into connected pieces, and the
// convex-hull perimeter of a piece (internal to fitting/measure).

#include <cstdint>
#include <limits>
#include <vector>

#include "core/mesh.h"

namespace station::measure::detail {

// One plane section: segments (2D, plane coordinates about the plane point) and their piece ids.
struct Section {
  std::vector<Eigen::Vector2d> a, b;  // segment end points
  std::vector<int> piece;             // connected piece of each segment
  std::vector<char> closed;           // per piece: a closed loop (every cut edge shared by two segments)
  int pieces = 0;
  Vec3 origin = Vec3::Zero(), e1 = Vec3::UnitX(), e2 = Vec3::UnitZ();  // plane frame
};

// Cuts the mesh with the plane through `point` with normal `normal`.
Section cut(const Mesh& mesh, const Vec3& point, const Vec3& normal);

// The piece enclosing the plane point, else (unless `enclosingOnly`) the piece nearest to it within
// maxRadius; -1 when none. Loops enclosing the point are nested, the inner ones being surface inside the
// skin (a fold, the inside of the mouth): the tape goes round the outermost (largest hull area). With
// `enclosingOnly` only closed loops count (an open piece, where the mesh was cut off, encloses nothing).
int pieceAround(const Section& section, double maxRadius, bool enclosingOnly = false);

// Perimeter of the convex hull of a piece's end points (m).
double hullPerimeter(const Section& section, int piece);

// Area centroid of the convex hull of a piece's end points, in 3D (the limb's centre where a tape wraps it).
Vec3 hullCentroid(const Section& section, int piece);

// The mesh with only the triangles whose vertices pass `keep` and only the vertices they use: a plane
// section searched many times over one region cuts only that region.
template <typename Keep>
Mesh trianglesWhere(const Mesh& mesh, Keep keep) {
  Mesh out;
  std::vector<std::uint32_t> index(mesh.positions.size(), std::numeric_limits<std::uint32_t>::max());
  auto use = [&](std::uint32_t v) {
    if (index[v] == std::numeric_limits<std::uint32_t>::max()) {
      index[v] = static_cast<std::uint32_t>(out.positions.size());
      out.positions.push_back(mesh.positions[v]);
    }
    return index[v];
  };
  for (const Tri& t : mesh.triangles)
    if (keep(mesh.positions[t[0]], mesh.positions[t[1]], mesh.positions[t[2]]))
      out.triangles.emplace_back(use(t[0]), use(t[1]), use(t[2]));
  return out;
}

}  // namespace station::measure::detail
