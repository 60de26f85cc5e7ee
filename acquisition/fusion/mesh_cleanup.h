#pragma once
// Clean-up of the extracted surface: floor cut, degenerate triangles, floating components below a share of
// the largest, unreferenced vertices (attributes kept in step). Internal to acquisition/fusion.

#include <cstddef>

#include "acquisition/fusion/marching_cubes.h"

namespace station::acquisition::detail {

// What the clean-up removed.
struct CleanupCounts {
  std::size_t floorTriangles = 0;      // triangles with a vertex below fusion.floor_cut_m
  std::size_t components = 0;          // components removed
  std::size_t componentTriangles = 0;  // their triangles
};

// Cleans the surface in place.
CleanupCounts cleanSurface(ExtractedSurface& surface, const FusionOptions& options);

// Removes vertices no triangle uses (keeps the per-vertex arrays in step).
void compactVertices(ExtractedSurface& surface);

}  // namespace station::acquisition::detail
