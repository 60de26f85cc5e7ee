#include "acquisition/fusion/mesh_cleanup.h"

#include <algorithm>

namespace station::acquisition::detail {

void compactVertices(ExtractedSurface& s) {
  Mesh& m = s.mesh;
  std::vector<std::uint32_t> remap(m.positions.size(), UINT32_MAX);
  std::uint32_t next = 0;
  for (Tri& t : m.triangles) {
    for (int i = 0; i < 3; ++i) {
      std::uint32_t& r = remap[t[i]];
      if (r == UINT32_MAX) r = next++;
      t[i] = r;
    }
  }
  std::vector<Vec3> positions(next);
  std::vector<float> sumCos(next);
  std::vector<std::uint8_t> views(next);
  const bool hasNormals = m.hasNormals();
  std::vector<Vec3f> normals(hasNormals ? next : 0);
  for (std::size_t v = 0; v < remap.size(); ++v) {
    if (remap[v] == UINT32_MAX) continue;
    positions[remap[v]] = m.positions[v];
    if (v < s.sumCos.size()) sumCos[remap[v]] = s.sumCos[v];
    if (v < s.viewCount.size()) views[remap[v]] = s.viewCount[v];
    if (hasNormals) normals[remap[v]] = m.normals[v];
  }
  m.positions = std::move(positions);
  m.normals = std::move(normals);
  s.sumCos = std::move(sumCos);
  s.viewCount = std::move(views);
}

CleanupCounts cleanSurface(ExtractedSurface& s, const FusionOptions& o) {
  CleanupCounts counts;
  Mesh& m = s.mesh;
  removeDegenerateTriangles(m, 0.0);
  const std::size_t before = m.triangles.size();
  std::erase_if(m.triangles, [&](const Tri& t) {
    return m.positions[t[0]].y() < o.floorCutMetres || m.positions[t[1]].y() < o.floorCutMetres ||
           m.positions[t[2]].y() < o.floorCutMetres;
  });
  counts.floorTriangles = before - m.triangles.size();
  compactVertices(s);
  if (m.triangles.empty()) return counts;
  const Components comps = connectedComponents(m);
  const std::size_t largest = *std::max_element(comps.triangleCounts.begin(), comps.triangleCounts.end());
  const double minTriangles = o.minComponentShare * static_cast<double>(largest);
  std::vector<bool> drop(comps.count(), false);
  for (std::size_t c = 0; c < comps.count(); ++c) {
    if (static_cast<double>(comps.triangleCounts[c]) < minTriangles) {
      drop[c] = true;
      ++counts.components;
      counts.componentTriangles += comps.triangleCounts[c];
    }
  }
  if (counts.components > 0) {
    std::erase_if(m.triangles, [&](const Tri& t) { return drop[comps.vertexComponent[t[0]]]; });
    compactVertices(s);
  }
  return counts;
}

}  // namespace station::acquisition::detail
