// checkGenericBody and the self-intersection test (uniform grid + edge/triangle crossings).
#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "fitting/body/body_internal.h"
#include "fitting/hanim/hanim.h"

namespace station::body {
namespace {

// True when segment pq crosses triangle abc strictly inside (Moller-Trumbore on the segment).
bool segmentCrossesTriangle(const Vec3& p, const Vec3& q, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 dir = q - p, e1 = b - a, e2 = c - a;
  const Vec3 h = dir.cross(e2);
  const double det = e1.dot(h);
  const double scale = e1.norm() * e2.norm() * dir.norm();
  if (std::abs(det) <= 1e-12 * scale) return false;  // parallel or coplanar: not counted
  const double inv = 1.0 / det;
  const Vec3 s = p - a;
  const double u = s.dot(h) * inv;
  if (u <= 1e-9 || u >= 1 - 1e-9) return false;
  const Vec3 qv = s.cross(e1);
  const double v = dir.dot(qv) * inv;
  if (v <= 1e-9 || u + v >= 1 - 1e-9) return false;
  const double t = e2.dot(qv) * inv;
  return t > 1e-9 && t < 1 - 1e-9;
}

bool trianglesIntersect(const Mesh& m, const Tri& x, const Tri& y) {
  const auto& P = m.positions;
  for (int e = 0; e < 3; ++e) {
    if (segmentCrossesTriangle(P[x[e]], P[x[(e + 1) % 3]], P[y[0]], P[y[1]], P[y[2]])) return true;
    if (segmentCrossesTriangle(P[y[e]], P[y[(e + 1) % 3]], P[x[0]], P[x[1]], P[x[2]])) return true;
  }
  return false;
}

}  // namespace

std::size_t countSelfIntersections(const Mesh& mesh) {
  if (mesh.triangles.empty()) return 0;
  const Eigen::AlignedBox3d box = boundingBox(mesh);
  double meanEdge = 0;
  for (const Tri& t : mesh.triangles)
    meanEdge += (mesh.positions[t[0]] - mesh.positions[t[1]]).norm();
  meanEdge /= static_cast<double>(mesh.triangles.size());
  const double cell = std::max(2.0 * meanEdge, 1e-6);
  auto cellOf = [&](const Vec3& p) {
    return Eigen::Vector3i(static_cast<int>(std::floor((p.x() - box.min().x()) / cell)),
                           static_cast<int>(std::floor((p.y() - box.min().y()) / cell)),
                           static_cast<int>(std::floor((p.z() - box.min().z()) / cell)));
  };
  auto key = [](const Eigen::Vector3i& c) {
    return (static_cast<std::int64_t>(c.x()) << 42) ^ (static_cast<std::int64_t>(c.y()) << 21) ^ c.z();
  };
  std::vector<Eigen::AlignedBox3d> boxes(mesh.triangles.size());
  std::unordered_map<std::int64_t, std::vector<std::uint32_t>> cells;
  for (std::uint32_t t = 0; t < mesh.triangles.size(); ++t) {
    for (int c = 0; c < 3; ++c)
      boxes[t].extend(mesh.positions[mesh.triangles[t][c]]);
    const Eigen::Vector3i lo = cellOf(boxes[t].min()), hi = cellOf(boxes[t].max());
    for (int i = lo.x(); i <= hi.x(); ++i)
      for (int j = lo.y(); j <= hi.y(); ++j)
        for (int k = lo.z(); k <= hi.z(); ++k)
          cells[key({i, j, k})].push_back(t);
  }
  std::size_t count = 0;
  for (const auto& [k, list] : cells) {
    for (std::size_t a = 0; a < list.size(); ++a)
      for (std::size_t b = a + 1; b < list.size(); ++b) {
        const std::uint32_t ta = list[a], tb = list[b];
        if (!boxes[ta].intersects(boxes[tb])) continue;
        // Test each pair once: in the cell holding the low corner of the two boxes' overlap.
        const Eigen::AlignedBox3d overlap = boxes[ta].intersection(boxes[tb]);
        if (key(cellOf(overlap.min())) != k) continue;
        const Tri& x = mesh.triangles[ta];
        const Tri& y = mesh.triangles[tb];
        bool shares = false;
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j)
            shares = shares || x[i] == y[j];
        if (shares) continue;
        if (trianglesIntersect(mesh, x, y)) ++count;
      }
  }
  return count;
}

BodyCheckReport checkGenericBody(const GenericBody& body) {
  BodyCheckReport r;
  const Mesh& m = body.skin;
  const auto& P = m.positions;
  r.vertices = m.vertexCount();
  r.triangles = m.triangleCount();
  const EdgeReport e = analyseEdges(m);
  r.boundaryEdges = e.boundaryEdges;
  r.nonManifoldEdges = e.nonManifoldEdges;
  r.misorientedEdges = e.misorientedEdges;
  r.degenerateTriangles = e.degenerateTriangles;
  r.components = connectedComponents(m).count();
  r.volume = signedVolume(m);
  r.intersectingPairs = countSelfIntersections(m);
  auto problem = [&](bool bad, const std::string& what) {
    if (bad) r.problems.push_back(what);
  };
  problem(!e.closed(), "skin not closed: " + std::to_string(e.boundaryEdges) + " boundary, " +
                           std::to_string(e.nonManifoldEdges) + " non-manifold edges");
  problem(e.misorientedEdges > 0, std::to_string(e.misorientedEdges) + " misoriented edges");
  problem(e.degenerateTriangles > 0, std::to_string(e.degenerateTriangles) + " degenerate triangles");
  problem(r.components != 1, std::to_string(r.components) + " connected components (want 1)");
  problem(!(r.volume > 0), "enclosed volume not positive: triangles face inwards");
  problem(r.intersectingPairs > 0, std::to_string(r.intersectingPairs) + " self-intersecting triangle pairs");

  // Contours: one point count per segment, counter-clockwise about the stack direction.
  for (const SkinSegment& s : body.segments) {
    const std::size_t nk = s.contours.size();
    std::vector<Vec3> centroids;
    for (const auto& c : s.contours) {
      Vec3 g = Vec3::Zero();
      for (std::uint32_t v : c)
        g += P[v] / static_cast<double>(c.size());
      centroids.push_back(g);
    }
    for (std::size_t k = 0; k < nk; ++k) {
      const auto& c = s.contours[k];
      if (c.size() != s.contours.front().size() || c.size() < 3) {
        ++r.badContours;
        continue;
      }
      Vec3 normal = Vec3::Zero();  // Newell's normal: twice the signed area vector
      for (std::size_t i = 0; i < c.size(); ++i)
        normal += P[c[i]].cross(P[c[(i + 1) % c.size()]]);
      Vec3 along = centroids[std::min(k + 1, nk - 1)] - centroids[k > 0 ? k - 1 : 0];
      if (nk == 1 && !s.caps.empty()) along = P[s.caps.front()] - centroids[0];
      if (!(normal.dot(along) > 0)) ++r.badContours;
    }
  }
  problem(r.badContours > 0,
          std::to_string(r.badContours) + " contours with a wrong point count or orientation");

  for (const SeamPair& p : body.seams) {
    const auto& a = body.segments[p.segmentA].vertices;
    const auto& b = body.segments[p.segmentB].vertices;
    const bool ok = p.localA < a.size() && p.localB < b.size() && a[p.localA] == p.vertex &&
                    b[p.localB] == p.vertex && P[a[p.localA]] == P[b[p.localB]] && p.segmentA != p.segmentB;
    if (!ok) ++r.badSeams;
  }
  problem(r.badSeams > 0, std::to_string(r.badSeams) + " inconsistent seam pairs");

  for (std::size_t v = 0; v < body.weights.size(); ++v) {
    const SkinWeights& w = body.weights[v];
    double sum = 0;
    bool ok = w.joints[0] >= 0;
    for (int i = 0; i < kMaxInfluences; ++i) {
      if (w.joints[i] < 0) {
        ok = ok && w.weights[i] == 0.0f;
        continue;
      }
      ok = ok && w.joints[i] < hanim::kJointCount && w.weights[i] >= 0.0f && std::isfinite(w.weights[i]);
      if (i > 0) ok = ok && w.weights[i] <= w.weights[i - 1];
      sum += w.weights[i];
    }
    if (!ok || std::abs(sum - 1.0) > 1e-5) ++r.badWeights;
  }
  problem(body.weights.size() != P.size(), "weights missing");
  problem(r.badWeights > 0, std::to_string(r.badWeights) + " vertices with invalid weights");
  return r;
}

}  // namespace station::body
