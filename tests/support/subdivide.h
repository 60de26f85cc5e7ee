#pragma once
// Midpoint subdivision of a test mesh with a per-vertex value (scan confidence): the benchmarks' large scans.

#include <algorithm>
#include <cstdint>
#include <map>
#include <utility>
#include <vector>

#include "core/mesh.h"

namespace station::testing {

// 1 -> 4 midpoint subdivision: every edge gets one shared midpoint (positions and `values` averaged);
// vertex normals are cleared (recompute them if needed).
inline void midpointSubdivide(Mesh& m, std::vector<float>& values) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> mid;
  auto midpoint = [&](std::uint32_t a, std::uint32_t b) {
    const auto key = std::minmax(a, b);
    const auto it = mid.find(key);
    if (it != mid.end()) return it->second;
    const auto id = static_cast<std::uint32_t>(m.positions.size());
    m.positions.push_back(0.5 * (m.positions[a] + m.positions[b]));
    values.push_back(0.5f * (values[a] + values[b]));
    mid.emplace(key, id);
    return id;
  };
  std::vector<Tri> out;
  out.reserve(4 * m.triangles.size());
  for (const Tri& t : m.triangles) {
    const std::uint32_t ab = midpoint(t[0], t[1]), bc = midpoint(t[1], t[2]), ca = midpoint(t[2], t[0]);
    out.emplace_back(t[0], ab, ca);
    out.emplace_back(ab, t[1], bc);
    out.emplace_back(ca, bc, t[2]);
    out.emplace_back(ab, bc, ca);
  }
  m.triangles = std::move(out);
  m.normals.clear();
}

}  // namespace station::testing
