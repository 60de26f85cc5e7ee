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
  int pieces = 0;
  Vec3 origin = Vec3::Zero(), e1 = Vec3::UnitX(), e2 = Vec3::UnitZ();  // plane frame
};

// Cuts the mesh with the plane through `point` with normal `normal`.
Section cut(const Mesh& mesh, const Vec3& point, const Vec3& normal);

// The piece enclosing the plane point (smallest hull area when several do), else the piece nearest to it
// within maxRadius; -1 when none.
int pieceAround(const Section& section, double maxRadius);

// Perimeter of the convex hull of a piece's end points (m).
double hullPerimeter(const Section& section, int piece);

}  // namespace station::measure::detail
