// Scoring statistics: area weighting describes the surface, not its vertex density.

#include <gtest/gtest.h>

#include "station/scoring.h"

namespace station {
namespace {

// A 1 m square (4 vertices) and, beside it, a 1 cm square cut into a 10 x 10 grid (121 vertices).
Mesh squareAndDenseSpeck(std::vector<double>& distances) {
  Mesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  distances.assign(4, 0.001);
  const std::uint32_t base = 4;
  for (int i = 0; i <= 10; ++i)
    for (int j = 0; j <= 10; ++j) {
      m.positions.push_back(Vec3(2 + 0.001 * i, 0.001 * j, 0));
      distances.push_back(0.05);
    }
  for (std::uint32_t i = 0; i < 10; ++i)
    for (std::uint32_t j = 0; j < 10; ++j) {
      const std::uint32_t a = base + i * 11 + j, b = a + 11;
      m.triangles.push_back({a, b, b + 1});
      m.triangles.push_back({a, b + 1, a + 1});
    }
  return m;
}

TEST(Scoring, AreaWeightingFollowsTheSurfaceNotTheVertexCount) {
  std::vector<double> d;
  const Mesh m = squareAndDenseSpeck(d);
  // Per vertex the speck dominates (121 of 125 vertices are 5 cm off) ...
  const SurfaceDistances perVertex = summariseDistances(d, 0.002);
  EXPECT_NEAR(perVertex.p95, 0.05, 1e-12);
  EXPECT_GT(perVertex.mean, 0.04);
  // ... per unit of area it is 1e-4 of the surface.
  const WeightedDistances w = areaWeightedDistances(m, d);
  EXPECT_NEAR(w.area, 1.0001, 1e-9);
  EXPECT_NEAR(w.p95, 0.001, 1e-12);
  EXPECT_NEAR(w.mean, (0.001 * 1.0 + 0.05 * 1e-4) / 1.0001, 1e-9);
  // A speck as large as the square takes the p95.
  Mesh big = m;
  for (std::size_t v = 4; v < big.positions.size(); ++v)
    big.positions[v] = Vec3(2, 0, 0) + 100.0 * (big.positions[v] - Vec3(2, 0, 0));
  EXPECT_NEAR(areaWeightedDistances(big, d).p95, 0.05, 1e-12);
  // No area: nothing measured.
  Mesh flat = m;
  flat.triangles.clear();
  EXPECT_EQ(areaWeightedDistances(flat, d).area, 0.0);
}

}  // namespace
}  // namespace station
