#include "fitting/measure/section.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <unordered_map>

namespace station::measure::detail {
namespace {

int findRoot(std::vector<int>& parent, int x) {
  while (parent[x] != x) {
    parent[x] = parent[parent[x]];
    x = parent[x];
  }
  return x;
}

std::vector<Eigen::Vector2d> hull(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(),
            [](const auto& l, const auto& r) { return l.x() < r.x() || (l.x() == r.x() && l.y() < r.y()); });
  if (p.size() < 3) return p;
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::vector<Eigen::Vector2d> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0)
      --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i]) <= 0)
      --k;
    h[k++] = p[i];
  }
  h.resize(k - 1);
  return h;
}

std::vector<Eigen::Vector2d> piecePoints(const Section& s, int piece) {
  std::vector<Eigen::Vector2d> pts;
  for (std::size_t i = 0; i < s.piece.size(); ++i) {
    if (s.piece[i] != piece) continue;
    pts.push_back(s.a[i]);
    pts.push_back(s.b[i]);
  }
  return pts;
}

double hullArea(const std::vector<Eigen::Vector2d>& h) {
  double area = 0;
  for (std::size_t i = 0; i < h.size(); ++i) {
    const auto& p = h[i];
    const auto& q = h[(i + 1) % h.size()];
    area += p.x() * q.y() - q.x() * p.y();
  }
  return std::abs(area) * 0.5;
}

}  // namespace

Section cut(const Mesh& mesh, const Vec3& point, const Vec3& normal) {
  Section s;
  s.origin = point;
  const Vec3 n = normal.normalized();
  const Vec3 helper = std::abs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  s.e1 = n.cross(helper).normalized();
  s.e2 = n.cross(s.e1);
  std::vector<double> d(mesh.positions.size());
  for (std::size_t v = 0; v < d.size(); ++v) {
    d[v] = (mesh.positions[v] - point).dot(n);
    if (d[v] == 0) d[v] = 1e-12;  // a vertex on the plane counts as above it
  }
  std::unordered_map<std::uint64_t, int> edgeId;
  std::vector<int> parent;
  std::vector<std::pair<int, int>> segEdges;
  auto edge = [&](std::uint32_t i, std::uint32_t j, Eigen::Vector2d& out) {
    if (i > j) std::swap(i, j);
    const double t = d[i] / (d[i] - d[j]);
    const Vec3 p = mesh.positions[i] + t * (mesh.positions[j] - mesh.positions[i]) - point;
    out = {p.dot(s.e1), p.dot(s.e2)};
    const std::uint64_t key = (static_cast<std::uint64_t>(i) << 32) | j;
    auto [it, inserted] = edgeId.emplace(key, static_cast<int>(parent.size()));
    if (inserted) parent.push_back(static_cast<int>(parent.size()));
    return it->second;
  };
  for (const Tri& t : mesh.triangles) {
    const bool s0 = d[t[0]] > 0, s1 = d[t[1]] > 0, s2 = d[t[2]] > 0;
    if (s0 == s1 && s1 == s2) continue;
    std::uint32_t lone, o1, o2;
    if (s0 != s1 && s0 != s2) {
      lone = t[0], o1 = t[1], o2 = t[2];
    } else if (s1 != s0 && s1 != s2) {
      lone = t[1], o1 = t[0], o2 = t[2];
    } else {
      lone = t[2], o1 = t[0], o2 = t[1];
    }
    Eigen::Vector2d a, b;
    const int ea = edge(lone, o1, a), eb = edge(lone, o2, b);
    s.a.push_back(a);
    s.b.push_back(b);
    segEdges.push_back({ea, eb});
    parent[findRoot(parent, ea)] = findRoot(parent, eb);
  }
  std::unordered_map<int, int> pieceOf;
  s.piece.resize(segEdges.size());
  for (std::size_t i = 0; i < segEdges.size(); ++i) {
    const int root = findRoot(parent, segEdges[i].first);
    auto [it, inserted] = pieceOf.emplace(root, static_cast<int>(pieceOf.size()));
    s.piece[i] = it->second;
  }
  s.pieces = static_cast<int>(pieceOf.size());
  std::vector<int> uses(parent.size(), 0);
  for (const auto& [ea, eb] : segEdges) {
    ++uses[ea];
    ++uses[eb];
  }
  s.closed.assign(s.pieces, 1);
  for (std::size_t i = 0; i < segEdges.size(); ++i)
    if (uses[segEdges[i].first] != 2 || uses[segEdges[i].second] != 2) s.closed[s.piece[i]] = 0;
  return s;
}

int pieceAround(const Section& s, double maxRadius, bool enclosingOnly) {
  std::vector<int> crossings(s.pieces, 0);
  std::vector<double> nearest(s.pieces, std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < s.a.size(); ++i) {
    const Eigen::Vector2d& a = s.a[i];
    const Eigen::Vector2d& b = s.b[i];
    if ((a.y() > 0) != (b.y() > 0)) {
      const double x = a.x() + (0 - a.y()) * (b.x() - a.x()) / (b.y() - a.y());
      if (x > 0) ++crossings[s.piece[i]];
    }
    nearest[s.piece[i]] = std::min({nearest[s.piece[i]], a.norm(), b.norm()});
  }
  int best = -1;
  double bestArea = -1;
  for (int p = 0; p < s.pieces; ++p) {
    if (crossings[p] % 2 == 0 || nearest[p] > maxRadius || (enclosingOnly && !s.closed[p])) continue;
    const double area = hullArea(hull(piecePoints(s, p)));
    if (area > bestArea) {
      bestArea = area;
      best = p;
    }
  }
  if (best >= 0 || enclosingOnly) return best;
  double bestDist = maxRadius;
  for (int p = 0; p < s.pieces; ++p) {
    if (nearest[p] <= bestDist) {
      bestDist = nearest[p];
      best = p;
    }
  }
  return best;
}

double hullPerimeter(const Section& s, int piece) {
  const std::vector<Eigen::Vector2d> h = hull(piecePoints(s, piece));
  if (h.size() < 2) return 0;
  double perimeter = 0;
  for (std::size_t i = 0; i < h.size(); ++i)
    perimeter += (h[(i + 1) % h.size()] - h[i]).norm();
  return perimeter;
}

Vec3 hullCentroid(const Section& s, int piece) {
  const std::vector<Eigen::Vector2d> h = hull(piecePoints(s, piece));
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  double area = 0;
  for (std::size_t i = 0; i < h.size(); ++i) {
    const Eigen::Vector2d& p = h[i];
    const Eigen::Vector2d& q = h[(i + 1) % h.size()];
    const double w = p.x() * q.y() - q.x() * p.y();
    area += w;
    c += w * (p + q);
  }
  if (std::abs(area) < 1e-12) {  // degenerate hull: the mean of its points
    c.setZero();
    for (const Eigen::Vector2d& p : h)
      c += p;
    if (!h.empty()) c /= static_cast<double>(h.size());
  } else {
    c /= 3.0 * area;
  }
  return s.origin + c.x() * s.e1 + c.y() * s.e2;
}

}  // namespace station::measure::detail
