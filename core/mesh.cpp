#include "core/mesh.h"

#include <algorithm>
#include <numeric>
#include <unordered_map>

namespace station {

Eigen::AlignedBox3d boundingBox(const Mesh& mesh) {
  Eigen::AlignedBox3d box;
  for (const Vec3& p : mesh.positions)
    box.extend(p);
  return box;
}

static Vec3 triangleCross(const Mesh& mesh, const Tri& t) {
  const Vec3& a = mesh.positions[t[0]];
  return (mesh.positions[t[1]] - a).cross(mesh.positions[t[2]] - a);
}

double surfaceArea(const Mesh& mesh) {
  double area = 0.0;
  for (const Tri& t : mesh.triangles)
    area += 0.5 * triangleCross(mesh, t).norm();
  return area;
}

Vec3 triangleNormal(const Mesh& mesh, std::size_t triangle) {
  Vec3 n = triangleCross(mesh, mesh.triangles[triangle]);
  const double len = n.norm();
  return len > 0.0 ? Vec3(n / len) : Vec3::Zero();
}

double triangleAltitude(std::span<const Vec3> positions, const Tri& t) {
  const Vec3& a = positions[t[0]];
  const Vec3& b = positions[t[1]];
  const Vec3& c = positions[t[2]];
  const double longest = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
  return longest > 0 ? (b - a).cross(c - a).norm() / longest : 0.0;
}

std::vector<std::uint8_t> turnedTriangles(std::span<const Tri> triangles, std::span<const Vec3> before,
                                          std::span<const Vec3> after) {
  std::vector<std::uint8_t> turned(triangles.size(), 0);
  auto cross = [](std::span<const Vec3> p, const Tri& t) {
    return (p[t[1]] - p[t[0]]).cross(p[t[2]] - p[t[0]]);
  };
  for (std::size_t i = 0; i < triangles.size(); ++i)
    turned[i] = cross(before, triangles[i]).dot(cross(after, triangles[i])) < 0;
  return turned;
}

std::vector<Vec3f> computeVertexNormals(const Mesh& mesh) {
  std::vector<Vec3> sum(mesh.positions.size(), Vec3::Zero());
  for (const Tri& t : mesh.triangles) {
    const Vec3 n = triangleCross(mesh, t);  // length = 2 * area: area weighting for free
    for (int k = 0; k < 3; ++k)
      sum[t[k]] += n;
  }
  std::vector<Vec3f> normals(sum.size());
  for (std::size_t i = 0; i < sum.size(); ++i) {
    const double len = sum[i].norm();
    normals[i] = len > 0.0 ? Vec3f((sum[i] / len).cast<float>()) : Vec3f::Zero();
  }
  return normals;
}

namespace {
struct DisjointSets {
  std::vector<std::uint32_t> parent;
  explicit DisjointSets(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  std::uint32_t find(std::uint32_t x) {
    while (parent[x] != x)
      x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(std::uint32_t a, std::uint32_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};
}  // namespace

Components connectedComponents(const Mesh& mesh) {
  DisjointSets sets(mesh.positions.size());
  for (const Tri& t : mesh.triangles) {
    sets.unite(t[0], t[1]);
    sets.unite(t[1], t[2]);
  }
  Components result;
  result.vertexComponent.resize(mesh.positions.size());
  std::unordered_map<std::uint32_t, std::uint32_t> rootToId;
  for (std::uint32_t v = 0; v < mesh.positions.size(); ++v) {
    const std::uint32_t root = sets.find(v);
    auto [it, inserted] = rootToId.try_emplace(root, static_cast<std::uint32_t>(rootToId.size()));
    if (inserted) {
      result.vertexCounts.push_back(0);
      result.triangleCounts.push_back(0);
    }
    result.vertexComponent[v] = it->second;
    ++result.vertexCounts[it->second];
  }
  for (const Tri& t : mesh.triangles)
    ++result.triangleCounts[result.vertexComponent[t[0]]];
  return result;
}

EdgeReport analyseEdges(const Mesh& mesh) {
  // Key: (min, max) vertex pair; value: count of uses, and signed direction sum.
  struct Use {
    int count = 0;
    int forward = 0;  // traversals min->max
  };
  std::unordered_map<std::uint64_t, Use> edges;
  edges.reserve(mesh.triangles.size() * 2);
  EdgeReport report;
  for (const Tri& t : mesh.triangles) {
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2] || triangleCross(mesh, t).squaredNorm() == 0.0) {
      ++report.degenerateTriangles;
    }
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = t[k], b = t[(k + 1) % 3];
      if (a == b) continue;
      const std::uint64_t key = (std::uint64_t(std::min(a, b)) << 32) | std::max(a, b);
      Use& use = edges[key];
      ++use.count;
      if (a < b) ++use.forward;
    }
  }
  report.edges = edges.size();
  for (const auto& [key, use] : edges) {
    if (use.count == 1) ++report.boundaryEdges;
    if (use.count >= 3) ++report.nonManifoldEdges;
    if (use.count == 2 && use.forward != 1) ++report.misorientedEdges;
  }
  return report;
}

double signedVolume(const Mesh& mesh) {
  double volume = 0.0;
  for (const Tri& t : mesh.triangles) {
    volume += mesh.positions[t[0]].dot(mesh.positions[t[1]].cross(mesh.positions[t[2]]));
  }
  return volume / 6.0;
}

void transformMesh(Mesh& mesh, const Eigen::Affine3d& transform) {
  for (Vec3& p : mesh.positions)
    p = transform * p;
  if (!mesh.normals.empty()) {
    const Eigen::Matrix3f normalMatrix = transform.linear().inverse().transpose().cast<float>();
    for (Vec3f& n : mesh.normals) {
      n = normalMatrix * n;
      const float len = n.norm();
      if (len > 0.0f) n /= len;
    }
  }
}

void appendMesh(Mesh& mesh, const Mesh& other) {
  const bool wasEmpty = mesh.positions.empty();
  const auto offset = static_cast<std::uint32_t>(mesh.positions.size());
  const bool keepNormals = (wasEmpty || mesh.hasNormals()) && other.hasNormals();
  const bool keepColours = (wasEmpty || mesh.hasColours()) && other.hasColours();
  const bool keepUvs = (wasEmpty || mesh.hasUvs()) && other.hasUvs();
  const bool keepGroups = (wasEmpty || mesh.hasGroups() || mesh.triangles.empty()) && other.hasGroups();
  mesh.positions.insert(mesh.positions.end(), other.positions.begin(), other.positions.end());
  if (keepNormals)
    mesh.normals.insert(mesh.normals.end(), other.normals.begin(), other.normals.end());
  else
    mesh.normals.clear();
  if (keepColours)
    mesh.colours.insert(mesh.colours.end(), other.colours.begin(), other.colours.end());
  else
    mesh.colours.clear();
  if (keepUvs)
    mesh.uvs.insert(mesh.uvs.end(), other.uvs.begin(), other.uvs.end());
  else
    mesh.uvs.clear();
  for (const Tri& t : other.triangles)
    mesh.triangles.push_back(t + Tri::Constant(offset));
  if (keepGroups) {
    for (std::int32_t g : other.triangleGroup) {
      const std::string& name = other.groupNames[static_cast<std::size_t>(g)];
      auto it = std::find(mesh.groupNames.begin(), mesh.groupNames.end(), name);
      if (it == mesh.groupNames.end()) it = mesh.groupNames.insert(mesh.groupNames.end(), name);
      mesh.triangleGroup.push_back(static_cast<std::int32_t>(it - mesh.groupNames.begin()));
    }
  } else {
    mesh.triangleGroup.clear();
  }
}

std::size_t removeDegenerateTriangles(Mesh& mesh, double minArea) {
  const bool groups = mesh.hasGroups();
  std::size_t kept = 0;
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    const Tri& t = mesh.triangles[i];
    const bool repeated = t[0] == t[1] || t[1] == t[2] || t[0] == t[2];
    if (repeated || 0.5 * triangleCross(mesh, t).norm() <= minArea) continue;
    mesh.triangles[kept] = t;
    if (groups) mesh.triangleGroup[kept] = mesh.triangleGroup[i];
    ++kept;
  }
  const std::size_t removed = mesh.triangles.size() - kept;
  mesh.triangles.resize(kept);
  if (groups) mesh.triangleGroup.resize(kept);
  return removed;
}

}  // namespace station
