#pragma once
// Marching cubes on the sparse TSDF: triangles only in cells whose eight corners were observed, vertices
// shared between cells (watertight inside the observed area), triangles facing free space (outward).
// The case table is derived at start-up from the cube's faces (ambiguous faces keep negative corners
// apart, the same rule seen from both cells sharing a face). Internal to acquisition/fusion.

#include <cstdint>
#include <vector>

#include "acquisition/fusion/tsdf_volume.h"
#include "core/mesh.h"

namespace station::acquisition::detail {

// The raw extracted surface with per-vertex provenance.
struct ExtractedSurface {
  Mesh mesh;                            // positions and triangles (no normals yet)
  std::vector<float> sumCos;            // per vertex, interpolated from the voxels
  std::vector<std::uint8_t> viewCount;  // per vertex, from the nearer voxel
};

// Polygons (loops of cube edge ids 0-11) of one corner-sign case (bit c set = corner c inside).
const std::vector<std::vector<int>>& marchingCubesCase(int caseIndex);

// Extracts the zero level of the volume (see the file comment), on all cores.
ExtractedSurface extractSurface(const TsdfVolume& volume, const FusionOptions& options);

}  // namespace station::acquisition::detail
