#include "fitting/refine/scan_index.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/parallel.h"
#include "fitting/hanim/hanim.h"

namespace station::refine {

float ScanIndex::confidenceAt(std::uint32_t triangle, float u, float v) const {
  if (confidence.empty() || mesh == nullptr || triangle >= mesh->triangles.size()) return 1.0f;
  const Tri& t = mesh->triangles[triangle];
  return (1.0f - u - v) * confidence[t[0]] + u * confidence[t[1]] + v * confidence[t[2]];
}

Result<ScanIndex> buildScanIndex(const Mesh& scan, std::span<const float> confidence) {
  if (scan.empty())
    return Error(ErrorCode::kInvalidArgument,
                 "refine: the scan has no triangles; fuse or import a scan before refinement");
  if (!confidence.empty() && confidence.size() != scan.positions.size())
    return Error(ErrorCode::kInvalidArgument,
                 "refine: scan confidence has " + std::to_string(confidence.size()) + " values for " +
                     std::to_string(scan.positions.size()) + " scan vertices; pass one per vertex or none");
  for (std::size_t i = 0; i < confidence.size(); ++i) {
    if (!(confidence[i] >= 0.0f && confidence[i] <= 1.0f))
      return Error(ErrorCode::kInvalidArgument,
                   "refine: scan confidence of vertex " + std::to_string(i) + " is outside [0, 1]");
  }
  for (std::size_t i = 0; i < scan.positions.size(); ++i) {
    if (!scan.positions[i].allFinite())
      return Error(ErrorCode::kInvalidArgument,
                   "refine: scan vertex " + std::to_string(i) + " is not finite; clean the scan first");
  }
  for (std::size_t t = 0; t < scan.triangles.size(); ++t) {
    if (scan.triangles[t].maxCoeff() >= scan.positions.size())
      return Error(ErrorCode::kInvalidArgument,
                   "refine: scan triangle " + std::to_string(t) + " names a vertex beyond the mesh");
  }
  STATION_ASSIGN_OR_RETURN(RayCaster caster, RayCaster::build(scan));
  ScanIndex index{&scan, confidence, {}, std::move(caster)};
  index.triangleNormals.resize(scan.triangles.size());
  parallelFor(scan.triangles.size(), 16384, [&](std::size_t begin, std::size_t end) {
    for (std::size_t t = begin; t < end; ++t)
      index.triangleNormals[t] = triangleNormal(scan, t).cast<float>();
  });
  return index;
}

std::vector<std::vector<std::uint32_t>> vertexNeighbours(std::size_t vertexCount,
                                                         std::span<const Tri> triangles) {
  std::vector<std::vector<std::uint32_t>> nb(vertexCount);
  for (const Tri& t : triangles) {
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = t[k], b = t[(k + 1) % 3];
      if (a >= vertexCount || b >= vertexCount) continue;
      nb[a].push_back(b);
      nb[b].push_back(a);
    }
  }
  for (auto& list : nb) {
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
  }
  return nb;
}

std::vector<int> ringsFrom(std::span<const Tri> triangles, std::span<const std::uint32_t> from,
                           const std::vector<std::vector<std::uint32_t>>& neighbours, int limit) {
  std::vector<int> ring(neighbours.size(), -1);
  std::vector<std::uint32_t> frontier;
  for (std::uint32_t tri : from)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t v = triangles[tri][k];
      if (ring[v] < 0) {
        ring[v] = 0;
        frontier.push_back(v);
      }
    }
  for (int r = 1; r <= limit; ++r) {
    std::vector<std::uint32_t> next;
    for (std::uint32_t v : frontier)
      for (std::uint32_t u : neighbours[v])
        if (ring[u] < 0) {
          ring[u] = r;
          next.push_back(u);
        }
    frontier.swap(next);
  }
  return ring;
}

std::vector<std::uint8_t> segmentAdjacency(const body::GenericBody& generic) {
  const int n = hanim::kJointCount;
  std::vector<std::uint8_t> adj(static_cast<std::size_t>(n) * n, 0);
  for (int s = 0; s < n; ++s)
    adj[s * n + s] = 1;
  // Segments around each vertex (from its triangles).
  std::vector<std::vector<int>> around(generic.skin.positions.size());
  for (std::size_t t = 0; t < generic.skin.triangles.size(); ++t) {
    const int s = generic.triangleSegment[t];
    for (int k = 0; k < 3; ++k)
      around[generic.skin.triangles[t][k]].push_back(s);
  }
  for (auto& list : around) {
    for (int a : list)
      for (int b : list)
        if (a >= 0 && b >= 0 && a < n && b < n) adj[a * n + b] = 1;
  }
  return adj;
}

std::vector<std::uint8_t> nearSegmentBoundary(const body::GenericBody& generic, int rings) {
  std::vector<std::uint8_t> near(generic.grid.size(), 0);
  for (std::size_t v = 0; v < generic.grid.size(); ++v) {
    const body::VertexGrid& g = generic.grid[v];
    if (g.segment < 0 || g.contour < 0) {
      near[v] = 1;
      continue;
    }
    const int count = static_cast<int>(generic.segments[g.segment].contours.size());
    near[v] = (g.contour < rings || g.contour >= count - rings) ? 1 : 0;
  }
  // Vertices shared by several segments are boundary vertices whatever their owner's contour index.
  for (const body::SeamPair& pair : generic.seams)
    near[pair.vertex] = 1;
  return near;
}

std::vector<float> weightOnJoints(const body::GenericBody& generic, const std::vector<std::uint8_t>& joints) {
  std::vector<float> out(generic.weights.size(), 0.0f);
  for (std::size_t v = 0; v < out.size(); ++v)
    for (int k = 0; k < body::kMaxInfluences; ++k) {
      const int joint = generic.weights[v].joints[k];  // -1: an unused influence
      if (joint >= 0 && static_cast<std::size_t>(joint) < joints.size() && joints[joint])
        out[v] += generic.weights[v].weights[k];
    }
  return out;
}

std::vector<std::uint32_t> verticesDominatedBy(const body::GenericBody& generic, int joint, float minWeight) {
  std::vector<std::uint32_t> out;
  for (std::size_t v = 0; v < generic.weights.size(); ++v) {
    const body::SkinWeights& w = generic.weights[v];
    for (int k = 0; k < body::kMaxInfluences; ++k) {
      if (w.joints[k] == joint && w.weights[k] >= minWeight) {
        out.push_back(static_cast<std::uint32_t>(v));
        break;
      }
    }
  }
  return out;
}

}  // namespace station::refine
