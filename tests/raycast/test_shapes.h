#pragma once
// Procedural meshes for the ray caster tests: icosphere, box, parallel squares.

#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <random>
#include <utility>

#include "core/mesh.h"

namespace station::testing {

// Unit-radius icosphere (scaled by radius), outward counter-clockwise triangles; level 0 = icosahedron.
inline Mesh makeIcosphere(int level, double radius = 1.0) {
  Mesh mesh;
  const double g = (1.0 + std::sqrt(5.0)) / 2.0;
  const double corners[12][3] = {{-1, g, 0},  {1, g, 0},  {-1, -g, 0}, {1, -g, 0}, {0, -1, g},  {0, 1, g},
                                 {0, -1, -g}, {0, 1, -g}, {g, 0, -1},  {g, 0, 1},  {-g, 0, -1}, {-g, 0, 1}};
  for (const auto& c : corners)
    mesh.positions.push_back(Vec3(c[0], c[1], c[2]).normalized());
  const std::uint32_t faces[20][3] = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                      {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                      {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                      {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (const auto& f : faces)
    mesh.triangles.push_back(Tri(f[0], f[1], f[2]));
  for (int l = 0; l < level; ++l) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> midpoints;
    auto midpoint = [&](std::uint32_t a, std::uint32_t b) {
      const auto key = std::minmax(a, b);
      const auto found = midpoints.find(key);
      if (found != midpoints.end()) return found->second;
      const auto index = static_cast<std::uint32_t>(mesh.positions.size());
      mesh.positions.push_back((mesh.positions[a] + mesh.positions[b]).normalized());
      midpoints.emplace(key, index);
      return index;
    };
    std::vector<Tri> next;
    for (const Tri& t : mesh.triangles) {
      const std::uint32_t ab = midpoint(t[0], t[1]), bc = midpoint(t[1], t[2]), ca = midpoint(t[2], t[0]);
      next.push_back(Tri(t[0], ab, ca));
      next.push_back(Tri(t[1], bc, ab));
      next.push_back(Tri(t[2], ca, bc));
      next.push_back(Tri(ab, bc, ca));
    }
    mesh.triangles = std::move(next);
  }
  for (Vec3& p : mesh.positions)
    p *= radius;
  return mesh;
}

// Icosphere whose vertex radii are randomly in [1 - amplitude, 1 + amplitude]: non-convex, irregular.
inline Mesh makeBumpySphere(int level, double amplitude, std::uint32_t seed) {
  Mesh mesh = makeIcosphere(level);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> bump(1.0 - amplitude, 1.0 + amplitude);
  for (Vec3& p : mesh.positions)
    p *= bump(rng);
  return mesh;
}

// Axis-aligned box [lo, hi] as 12 outward counter-clockwise triangles.
inline Mesh makeBox(const Vec3& lo, const Vec3& hi) {
  Mesh mesh;
  for (int i = 0; i < 8; ++i) {
    mesh.positions.push_back(Vec3(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(), i & 4 ? hi.z() : lo.z()));
  }
  // Corner index bit 0 = x, bit 1 = y, bit 2 = z; each quad is listed counter-clockwise from outside.
  const std::uint32_t quads[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4},
                                     {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
  for (const auto& q : quads) {
    mesh.triangles.push_back(Tri(q[0], q[1], q[2]));
    mesh.triangles.push_back(Tri(q[0], q[2], q[3]));
  }
  return mesh;
}

// Two squares [-1,1]^2 at z = 0 and z = gap, both facing +z.
inline Mesh makeTwoPlanes(double gap) {
  Mesh mesh;
  for (double z : {0.0, gap}) {
    const auto base = static_cast<std::uint32_t>(mesh.positions.size());
    mesh.positions.push_back(Vec3(-1, -1, z));
    mesh.positions.push_back(Vec3(1, -1, z));
    mesh.positions.push_back(Vec3(1, 1, z));
    mesh.positions.push_back(Vec3(-1, 1, z));
    mesh.triangles.push_back(Tri(base, base + 1, base + 2));
    mesh.triangles.push_back(Tri(base, base + 2, base + 3));
  }
  return mesh;
}

}  // namespace station::testing
