// Scoring statistics: area weighting describes the surface, not its vertex density; cavities no line of
// sight reaches are told from the outer surface.

#include <gtest/gtest.h>

#include <cmath>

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

// A UV sphere of `radius` about `centre` (normals outward), appended to `m`.
void addSphere(Mesh& m, const Vec3& centre, double radius) {
  constexpr int kRings = 16, kSectors = 24;
  const std::uint32_t base = static_cast<std::uint32_t>(m.positions.size());
  for (int i = 0; i <= kRings; ++i)
    for (int j = 0; j < kSectors; ++j) {
      const double theta = 3.14159265358979323846 * i / kRings,
                   phi = 2 * 3.14159265358979323846 * j / kSectors;
      m.positions.push_back(centre + radius * Vec3(std::sin(theta) * std::cos(phi), std::cos(theta),
                                                   std::sin(theta) * std::sin(phi)));
    }
  for (int i = 0; i < kRings; ++i)
    for (int j = 0; j < kSectors; ++j) {
      const std::uint32_t a = base + i * kSectors + j, b = base + i * kSectors + (j + 1) % kSectors;
      const std::uint32_t c = a + kSectors, d = b + kSectors;
      m.triangles.push_back({a, b, d});
      m.triangles.push_back({a, d, c});
    }
}

TEST(Scoring, CavitiesAreToldFromTheOuterSurface) {
  // A 10 cm ball with a 2 cm ball inside it (a closed cavity: every ray from it meets the outer shell) and a
  // 2 cm ball 30 cm away (outside: its rays leave).
  Mesh m;
  addSphere(m, Vec3(0, 0, 0), 0.10);
  const std::size_t outer = m.positions.size();
  addSphere(m, Vec3(0.01, 0, 0), 0.02);
  const std::size_t inner = m.positions.size();
  addSphere(m, Vec3(0.3, 0, 0), 0.02);
  m.normals = computeVertexNormals(m);
  // The outward orientation is what the test relies on: the outer ball's normals point away from its centre.
  ASSERT_GT(m.normals[outer / 2].cast<double>().dot(m.positions[outer / 2]), 0.0);
  const std::vector<std::uint8_t> exposed = exposedVertices(m, 48, 0.5, 0.15);
  ASSERT_EQ(exposed.size(), m.positions.size());
  std::size_t outerExposed = 0, innerExposed = 0, farExposed = 0;
  for (std::size_t v = 0; v < exposed.size(); ++v)
    (v < outer ? outerExposed : v < inner ? innerExposed : farExposed) += exposed[v];
  EXPECT_EQ(outerExposed, outer);
  EXPECT_EQ(innerExposed, 0u);
  EXPECT_EQ(farExposed, m.positions.size() - inner);
  // The cavity left out of the area-weighted statistics: only the outer surfaces' distances count.
  std::vector<double> d(m.positions.size(), 0.001);
  for (std::size_t v = outer; v < inner; ++v)
    d[v] = 0.05;
  EXPECT_GT(areaWeightedDistances(m, d).mean, 0.001);
  EXPECT_NEAR(areaWeightedDistances(m, d, exposed).mean, 0.001, 1e-12);
}

}  // namespace
}  // namespace station
