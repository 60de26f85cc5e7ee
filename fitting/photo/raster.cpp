// Pixel-centre triangle coverage (edge functions over each triangle's bounding box).
#include "fitting/photo/raster.h"

namespace station::photo {

void fillTriangles(std::span<const Eigen::Vector2d> points, std::span<const std::uint8_t> valid,
                   std::span<const Tri> triangles, int width, int height, std::uint8_t value,
                   std::vector<std::uint8_t>& out) {
  out.resize(static_cast<std::size_t>(std::max(0, width)) * std::max(0, height), 0);
  for (const Tri& t : triangles) {
    if (!valid[t[0]] || !valid[t[1]] || !valid[t[2]]) continue;
    forEachCoveredCell(points[t[0]], points[t[1]], points[t[2]], width, height,
                       [&](int c, int r) { out[static_cast<std::size_t>(r) * width + c] = value; });
  }
}

}  // namespace station::photo
