#pragma once
// A scan prepared for refinement queries: ray caster, triangle normals and per-vertex confidence, plus the
// small mesh-graph helpers the refinement stages share (vertex neighbours, segment adjacency).

#include <cstdint>
#include <span>
#include <vector>

#include "core/mesh.h"
#include "core/raycast/ray_caster.h"
#include "core/result.h"
#include "fitting/body/generic_body.h"

namespace station::refine {

// The scan with its acceleration structure. Keeps a pointer to the mesh and the confidence: both must
// outlive the index.
struct ScanIndex {
  const Mesh* mesh = nullptr;
  std::span<const float> confidence;   // per scan vertex, empty = every vertex fully trusted
  std::vector<Vec3f> triangleNormals;  // unit geometric normal per scan triangle
  RayCaster caster;

  // Confidence interpolated at barycentric (u, v) of a triangle (1 when no confidence was given).
  float confidenceAt(std::uint32_t triangle, float u, float v) const;
};

// Builds the index. Errors: empty scan, confidence of the wrong size or outside [0, 1], non-finite points.
Result<ScanIndex> buildScanIndex(const Mesh& scan, std::span<const float> confidence);

// Neighbour lists of every vertex over the triangle edges (sorted, unique).
std::vector<std::vector<std::uint32_t>> vertexNeighbours(std::size_t vertexCount,
                                                         std::span<const Tri> triangles);

// Edge-ring distance of every vertex from the corners of the triangles listed, up to `limit` rings (-1
// beyond): ring 0 the corners themselves, ring r their neighbours r edges away.
std::vector<int> ringsFrom(std::span<const Tri> triangles, std::span<const std::uint32_t> from,
                           const std::vector<std::vector<std::uint32_t>>& neighbours, int limit);

// 71x71 matrix (row-major, 1 = adjacent): a segment is adjacent to itself and to every segment it shares a
// skin vertex with.
std::vector<std::uint8_t> segmentAdjacency(const body::GenericBody& generic);

// Per vertex: true when the vertex lies within `rings` contours of its segment's first or last contour
// (or is a cap apex), i.e. near a boundary where a hit on a neighbouring segment is plausible.
std::vector<std::uint8_t> nearSegmentBoundary(const body::GenericBody& generic, int rings);

// Per vertex, its skin weights summed over the joints `joints` flags (one flag per LOA-2 joint index).
std::vector<float> weightOnJoints(const body::GenericBody& generic, const std::vector<std::uint8_t>& joints);

// Vertices whose skin weight on `joint` is at least minWeight (the rigid part of the joint's segment).
std::vector<std::uint32_t> verticesDominatedBy(const body::GenericBody& generic, int joint, float minWeight);

}  // namespace station::refine
