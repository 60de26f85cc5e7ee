#pragma once
// Triangle coverage by pixel centres: the convention of the renderers (one ray through each pixel's centre),
// so a mesh rasterised here and the same mesh ray-cast into a photo cover the same pixels. (OpenCV's polygon
// fill also sets every pixel its outline touches: about half a pixel too wide on every side.)

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "core/mesh.h"

namespace station::photo {

// Calls f(c, r) for every cell of a width x height grid whose centre (c + 0.5, r + 0.5) lies inside or on the
// edge of triangle (a, b, c) (cell units: cell c covers [c, c + 1)); nothing for a degenerate triangle.
template <class F>
void forEachCoveredCell(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                        int width, int height, F&& f) {
  const double area = (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
  if (!(std::abs(area) >= 1e-12)) return;  // also NaN
  const double sign = area > 0 ? 1.0 : -1.0;
  // Centre x in [min, max] -> c in [ceil(min - 0.5), floor(max - 0.5)].
  const int c0 = std::max(0, static_cast<int>(std::ceil(std::min({a.x(), b.x(), c.x()}) - 0.5)));
  const int c1 = std::min(width - 1, static_cast<int>(std::floor(std::max({a.x(), b.x(), c.x()}) - 0.5)));
  const int r0 = std::max(0, static_cast<int>(std::ceil(std::min({a.y(), b.y(), c.y()}) - 0.5)));
  const int r1 = std::min(height - 1, static_cast<int>(std::floor(std::max({a.y(), b.y(), c.y()}) - 0.5)));
  // Per row, each edge's inside half-plane is an interval of x: their intersection is the row's span.
  const Eigen::Vector2d* v[3] = {&a, &b, &c};
  for (int r = r0; r <= r1; ++r) {
    const double y = r + 0.5;
    double lo = c0 + 0.5, hi = c1 + 0.5;
    for (int e = 0; e < 3 && lo <= hi; ++e) {
      const Eigen::Vector2d& p = *v[e];
      const Eigen::Vector2d& q = *v[(e + 1) % 3];
      // sign * ((q - p).x * (y - p.y) - (q - p).y * (x - p.x)) >= 0  <=>  A x + B >= 0
      const double A = -sign * (q.y() - p.y());
      const double B = sign * ((q.x() - p.x()) * (y - p.y()) + (q.y() - p.y()) * p.x());
      if (A > 0)
        lo = std::max(lo, -B / A);
      else if (A < 0)
        hi = std::min(hi, -B / A);
      else if (B < 0)
        hi = lo - 1;
    }
    if (lo > hi) continue;
    const int first = std::max(c0, static_cast<int>(std::ceil(lo - 0.5)));
    const int last = std::min(c1, static_cast<int>(std::floor(hi - 0.5)));
    for (int col = first; col <= last; ++col)
      f(col, r);
  }
}

// Sets out[r * width + c] = value for every cell (c, r) whose centre (c + 0.5, r + 0.5) lies inside (or on
// the edge of) a triangle of `points` (cell units: cell c covers [c, c + 1)); points whose `valid` is 0 drop
// their triangles. Degenerate triangles cover nothing; either winding counts.
void fillTriangles(std::span<const Eigen::Vector2d> points, std::span<const std::uint8_t> valid,
                   std::span<const Tri> triangles, int width, int height, std::uint8_t value,
                   std::vector<std::uint8_t>& out);

}  // namespace station::photo
