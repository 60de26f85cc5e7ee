#pragma once
// Mesh: an indexed triangle mesh with optional per-vertex attributes and a per-triangle group.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace station {

using Vec3 = Eigen::Vector3d;
using Vec3f = Eigen::Vector3f;
using Vec2f = Eigen::Vector2f;
using Tri = Eigen::Matrix<std::uint32_t, 3, 1>;
using Rgb8 = Eigen::Matrix<std::uint8_t, 3, 1>;

// Indexed triangle mesh. Optional arrays are empty or have one entry per vertex (per triangle for
// triangleGroup). Units are whatever the source used until placed in the world frame (metres).
struct Mesh {
  std::vector<Vec3> positions;              // vertex positions
  std::vector<Tri> triangles;               // counter-clockwise seen from outside
  std::vector<Vec3f> normals;               // optional, unit length, per vertex
  std::vector<Rgb8> colours;                // optional, per vertex
  std::vector<Vec2f> uvs;                   // optional, per vertex, [0,1]^2, v up
  std::vector<std::int32_t> triangleGroup;  // optional, index into groupNames per triangle
  std::vector<std::string> groupNames;      // names of the groups (OBJ g/o, VRML Shape DEF, X3D DEF)

  std::size_t vertexCount() const { return positions.size(); }
  std::size_t triangleCount() const { return triangles.size(); }
  bool empty() const { return positions.empty() || triangles.empty(); }
  bool hasNormals() const { return !normals.empty() && normals.size() == positions.size(); }
  bool hasColours() const { return !colours.empty() && colours.size() == positions.size(); }
  bool hasUvs() const { return !uvs.empty() && uvs.size() == positions.size(); }
  bool hasGroups() const { return !triangleGroup.empty() && triangleGroup.size() == triangles.size(); }
};

// Axis-aligned bounding box of the positions (empty box for an empty mesh).
Eigen::AlignedBox3d boundingBox(const Mesh& mesh);
// Total surface area.
double surfaceArea(const Mesh& mesh);
// Area-weighted per-vertex normals from the triangles (zero vectors for isolated vertices).
std::vector<Vec3f> computeVertexNormals(const Mesh& mesh);
// Unit normal of one triangle (zero for a degenerate triangle).
Vec3 triangleNormal(const Mesh& mesh, std::size_t triangle);
// Smallest altitude of triangle `t` over `positions`: twice its area over its longest edge (0 when
// degenerate).
double triangleAltitude(std::span<const Vec3> positions, const Tri& t);
// Per triangle, 1 where its normal with positions `after` points more than 90 degrees away from its normal
// with positions `before` (the same vertex indices): a fold or a turned-over triangle. Degenerate: 0.
std::vector<std::uint8_t> turnedTriangles(std::span<const Tri> triangles, std::span<const Vec3> before,
                                          std::span<const Vec3> after);

// Connected components over shared vertices: component id per vertex, and the count.
struct Components {
  std::vector<std::uint32_t> vertexComponent;  // per vertex
  std::vector<std::size_t> vertexCounts;       // per component
  std::vector<std::size_t> triangleCounts;     // per component
  std::size_t count() const { return vertexCounts.size(); }
};
Components connectedComponents(const Mesh& mesh);

// Edge statistics that decide whether a mesh is closed and manifold.
struct EdgeReport {
  std::size_t edges = 0;                // distinct undirected edges
  std::size_t boundaryEdges = 0;        // used by exactly one triangle
  std::size_t nonManifoldEdges = 0;     // used by three or more triangles
  std::size_t misorientedEdges = 0;     // two triangles traverse it in the same direction
  std::size_t degenerateTriangles = 0;  // repeated vertex index or zero area
  bool closed() const { return boundaryEdges == 0 && nonManifoldEdges == 0; }
};
EdgeReport analyseEdges(const Mesh& mesh);

// Signed volume enclosed (positive for outward-facing triangles of a closed mesh).
double signedVolume(const Mesh& mesh);

// Applies an affine transform to positions and normals in place.
void transformMesh(Mesh& mesh, const Eigen::Affine3d& transform);

// Appends `other` to `mesh` (indices shifted; groups merged by name; attributes kept only if both have them).
void appendMesh(Mesh& mesh, const Mesh& other);

// Drops triangles whose indices repeat or whose area is below minArea (keeps groups in step).
std::size_t removeDegenerateTriangles(Mesh& mesh, double minArea = 0.0);

}  // namespace station
