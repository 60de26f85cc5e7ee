#pragma once
// Plane sections of a triangle mesh: segments in plane coordinates grouped into connected pieces, and the
// convex-hull perimeter of a piece (internal to fitting/measure).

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

}  // namespace station::measure::detail
