#pragma once
// Internals shared by the generic body's source files (not part of the public API).

#include <cstdint>
#include <vector>

#include "fitting/body/generic_body.h"

namespace station::body::detail {

// Builds skeleton, skin grid, seams and regions (positions + topology); weights/UVs/sites come after.
void buildGrid(GenericBody& body);
// Skin weights from smooth per-joint subtree fields (at most 4 joints, normalised, descending).
void computeWeights(GenericBody& body);
// Fixed UV atlas: one rectangle per skin segment, u around the contour, v along the stack.
void computeUvs(GenericBody& body);
// Attaches every hanim site to the closest skin point.
void attachSites(GenericBody& body);
// Fills SkinSegment::vertices and the seam table from the contours.
void buildSeams(GenericBody& body);

// Closest point on triangle abc to p; returns the barycentric weights of a, b, c.
Vec3 closestPointOnTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c, Vec3* barycentric);
// Unique undirected edges of a mesh's triangles as (low, high) pairs, sorted.
std::vector<std::pair<std::uint32_t, std::uint32_t>> uniqueEdges(const Mesh& mesh);

}  // namespace station::body::detail
