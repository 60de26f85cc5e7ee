// Seams, skin weights, UV atlas and sites of the generic body (everything derived from the grid).
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <queue>
#include <string_view>

#include "fitting/body/body_internal.h"
#include "fitting/hanim/hanim.h"

namespace station::body::detail {

std::vector<std::pair<std::uint32_t, std::uint32_t>> uniqueEdges(const Mesh& mesh) {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> edges;
  edges.reserve(mesh.triangles.size() * 3);
  for (const Tri& t : mesh.triangles)
    for (int e = 0; e < 3; ++e) {
      const std::uint32_t a = t[e], b = t[(e + 1) % 3];
      edges.emplace_back(std::min(a, b), std::max(a, b));
    }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  return edges;
}

void buildSeams(GenericBody& body) {
  std::vector<std::vector<std::pair<int, std::uint32_t>>> uses(body.skin.positions.size());
  for (SkinSegment& s : body.segments) {
    s.vertices.clear();
    s.triangles.clear();
    std::map<std::uint32_t, std::uint32_t> local;
    auto add = [&](std::uint32_t v) {
      if (local.emplace(v, static_cast<std::uint32_t>(s.vertices.size())).second) {
        uses[v].emplace_back(s.joint, static_cast<std::uint32_t>(s.vertices.size()));
        s.vertices.push_back(v);
      }
    };
    for (const auto& c : s.contours)
      for (std::uint32_t v : c)
        add(v);
    for (std::uint32_t v : s.caps)
      add(v);
  }
  for (std::size_t t = 0; t < body.triangleSegment.size(); ++t)
    body.segments[body.triangleSegment[t]].triangles.push_back(static_cast<std::uint32_t>(t));
  body.seams.clear();
  for (std::uint32_t v = 0; v < uses.size(); ++v)
    for (std::size_t i = 0; i < uses[v].size(); ++i)
      for (std::size_t j = i + 1; j < uses[v].size(); ++j)
        body.seams.push_back({uses[v][i].first, uses[v][i].second, uses[v][j].first, uses[v][j].second, v});
}

namespace {

double smoothstep01(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}

// Multi-source Dijkstra along skin edges from `sources`; unreached vertices stay at infinity.
std::vector<double> skinDistances(const std::vector<std::vector<std::pair<std::uint32_t, double>>>& adj,
                                  const std::vector<std::uint32_t>& sources) {
  std::vector<double> dist(adj.size(), std::numeric_limits<double>::infinity());
  using Item = std::pair<double, std::uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
  for (std::uint32_t v : sources) {
    dist[v] = 0;
    queue.emplace(0.0, v);
  }
  while (!queue.empty()) {
    const auto [d, v] = queue.top();
    queue.pop();
    if (d > dist[v]) continue;
    for (const auto& [u, len] : adj[v])
      if (d + len < dist[u]) {
        dist[u] = d + len;
        queue.emplace(dist[u], u);
      }
  }
  return dist;
}

// Band half-width over the boundary contour's mean radius. Wider than the default where a 90-degree bend
// needs it: the head is much wider than the neck top contour, the toe joint sits on the sole, and the hips
// blend over the buttocks and groin. (v2 widened vl5 to 2.6 while its pivot sat at the back; v3 moved the
// pivot, see placeTrunkPivots, and a narrower band loses less: LBS loses about a third of the band's volume.)
double bandRadii(std::string_view joint) {
  if (joint == "vl5") return 2.0;
  if (joint == "skullbase") return 2.85;
  if (joint == "l_midtarsal" || joint == "r_midtarsal") return 3.0;
  if (joint == "l_hip" || joint == "r_hip") return 2.25;
  return 2.0;
}

}  // namespace

// Weights from "subtree" fields. For every joint J, F_J(v) in [0,1] says how much vertex v follows J's
// subtree: 1 deep inside the skin of J and its descendants, 0 far outside, and in between a smoothstep of
// the signed skin-path distance to the boundary contour between inside and outside (where the segments
// meet, at the joint). Bending J alone turns every vertex by exactly F_J, so a wide smooth F_J is a wide
// smooth bend. Band half-widths: bandRadii() x the boundary contour's mean radius (1.5 limb radii and
// more), at least kBandEdges stack edges; LOA-2 joints (spine, neck, fingers), which sit close together,
// at most kLoa2Bones x their mean bone length so that few bands overlap. Joints without skin of their own
// (clavicle, scapula, metacarpals) use their skinned child's band moved proximally by half their bone,
// so they carry the yoke/chest and the palm next to the limb. The fields are made consistent (a parent
// at least its children's sum; fingers fanning out of one contour share the palm), smoothed over the
// skin graph, and turned into weights w_J = F_J - sum F_child. A vertex with more than 4 influences
// hands its smallest ones to their nearest influencing ancestor, which changes only that joint's field.
void computeWeights(GenericBody& body) {
  const std::size_t n = body.skin.positions.size();
  const auto& P = body.skin.positions;
  const int J = hanim::kJointCount;
  std::vector<std::vector<std::pair<std::uint32_t, double>>> adj(n);
  for (const auto& [a, b] : uniqueEdges(body.skin)) {
    const double len = (P[a] - P[b]).norm();
    adj[a].emplace_back(b, len);
    adj[b].emplace_back(a, len);
  }
  // inSubtree[a][b]: joint b is a or one of a's descendants. Parents come before children in the table.
  std::vector<std::vector<char>> inSubtree(J, std::vector<char>(J, 0));
  for (int b = 0; b < J; ++b)
    for (int a = b; a >= 0; a = body.jointParents[a])
      inSubtree[a][b] = 1;
  std::vector<std::vector<int>> children(J);
  for (int j = 1; j < J; ++j)
    children[body.jointParents[j]].push_back(j);
  // Segments holding each vertex (boundary contours belong to two or more segments).
  std::vector<std::vector<int>> holders(n);
  for (const SkinSegment& s : body.segments)
    for (std::uint32_t v : s.vertices)
      holders[v].push_back(s.joint);
  std::vector<char> hasSkin(J, 0);
  for (const SkinSegment& s : body.segments)
    hasSkin[s.joint] = !s.empty();

  constexpr double kBandEdges = 2.5;      // half-width at least this many mean stack edges
  constexpr double kLoa2Bones = 1.5;      // LOA-2 half-width at most this many mean bone lengths
  constexpr double kProximalShift = 0.5;  // skinless joint: band moved by this fraction of its bone
  constexpr double kSkinlessEdges = 1.5;  // skinless joint: half-width at least this x the edge minimum
  constexpr int kSmoothingSteps = 3;      // Jacobi steps of the graph Laplacian on every field
  std::vector<std::vector<double>> field(J);
  field[0].assign(n, 1.0);  // HumanoidRoot: everything follows the root
  for (int j = 1; j < J; ++j) {
    field[j].assign(n, 0.0);
    // Boundary: vertices held both by segments of J's subtree and by others.
    const int parent = body.jointParents[j];
    std::vector<std::uint32_t> boundary;
    std::vector<char> inside(n, 0), isBoundary(n, 0);
    bool touchesGrandparent = false;
    for (std::uint32_t v = 0; v < n; ++v) {
      int in = 0;
      bool beyondParent = false;
      for (int s : holders[v]) {
        in += inSubtree[j][s];
        beyondParent = beyondParent || !inSubtree[parent][s];
      }
      inside[v] = in > 0;
      if (in > 0 && in < static_cast<int>(holders[v].size())) {
        boundary.push_back(v);
        isBoundary[v] = 1;
        // A child whose first contour touches its grandparent's skin (the thumb shares five points with
        // the wrist contour) keeps its whole band inside its own skin, so it has no weight there.
        touchesGrandparent = touchesGrandparent || (hasSkin[parent] && beyondParent);
      }
    }
    if (boundary.empty()) continue;  // no skin below this joint
    Vec3 centroid = Vec3::Zero();
    for (std::uint32_t v : boundary)
      centroid += P[v] / static_cast<double>(boundary.size());
    double radius = 0, edge = 0;
    std::size_t edges = 0;
    for (std::uint32_t v : boundary) {
      radius += (P[v] - centroid).norm() / static_cast<double>(boundary.size());
      for (const auto& [u, len] : adj[v]) {
        if (isBoundary[u]) continue;  // edges along the contour do not measure the stack spacing
        edge += len;
        ++edges;
      }
    }
    const double edgeWidth = kBandEdges * edge / static_cast<double>(std::max<std::size_t>(edges, 1));
    double h = std::max(bandRadii(hanim::joints()[j].name) * radius, edgeWidth), shift = 0;
    if (hasSkin[j] && hanim::joints()[j].loa >= 2) {
      double bone = (body.jointCentres[j] - body.jointCentres[parent]).norm(), count = 1;
      for (int c : children[j])
        if (hasSkin[c]) {
          bone += (body.jointCentres[c] - body.jointCentres[j]).norm();
          count += 1;
          break;
        }
      h = std::max(edgeWidth, std::min(h, kLoa2Bones * bone / count));
    }
    if (touchesGrandparent) shift = -h;
    if (!hasSkin[j]) {
      int c = j;  // the skinned descendant whose boundary this joint shares
      while (!hasSkin[c] && children[c].size() == 1)
        c = children[c].front();
      if (c != j && hasSkin[c]) {
        shift = kProximalShift * (body.jointCentres[c] - body.jointCentres[j]).norm();
        h = std::max({h, 0.5 * shift, kSkinlessEdges * edgeWidth});
      }
    }
    const std::vector<double> d = skinDistances(adj, boundary);
    for (std::uint32_t v = 0; v < n; ++v)
      field[j][v] = smoothstep01(0.5 + ((inside[v] ? d[v] : -d[v]) + shift) / (2.0 * h));
  }
  // Consistency, bottom-up: a parent follows at least as much as its children together, so a narrow
  // spine band never cuts into the wide bands of the arms. Fingers fanning out of one contour (more than
  // two children) share the palm: their sum is scaled to their largest, the field of their union.
  for (int j = J - 1; j > 0; --j) {
    if (children[j].empty()) continue;
    for (std::uint32_t v = 0; v < n; ++v) {
      double sum = 0, most = 0;
      for (int c : children[j]) {
        sum += field[c][v];
        most = std::max(most, field[c][v]);
      }
      if (children[j].size() > 2 && sum > most) {
        for (int c : children[j])
          field[c][v] *= most / sum;
        sum = most;
      }
      field[j][v] = std::max(field[j][v], std::min(sum, 1.0));
    }
  }
  // Smooth all fields by the same Jacobi steps (one linear operator keeps the order between fields).
  for (int step = 0; step < kSmoothingSteps; ++step)
    for (int j = 1; j < J; ++j) {
      std::vector<double> next(n);
      for (std::uint32_t v = 0; v < n; ++v) {
        double sum = 0;
        for (const auto& [u, len] : adj[v])
          sum += field[j][u];
        next[v] =
            0.5 * field[j][v] + 0.5 * sum / static_cast<double>(std::max<std::size_t>(adj[v].size(), 1));
      }
      field[j] = std::move(next);
    }
  // Consistency, top-down: children never exceed their parent, siblings together never exceed it.
  for (int j = 0; j < J; ++j) {
    if (children[j].empty()) continue;
    for (std::uint32_t v = 0; v < n; ++v) {
      double sum = 0;
      for (int c : children[j]) {
        field[c][v] = std::min(field[c][v], field[j][v]);
        sum += field[c][v];
      }
      if (sum > field[j][v] && sum > 0)
        for (int c : children[j])
          field[c][v] *= field[j][v] / sum;
    }
  }
  body.weights.assign(n, {});
  for (std::uint32_t v = 0; v < n; ++v) {
    std::vector<std::pair<int, double>> c;
    for (int j = 0; j < J; ++j) {
      double w = field[j][v];
      for (int k : children[j])
        w -= field[k][v];
      if (w > 1e-6) c.emplace_back(j, w);
    }
    while (c.size() > kMaxInfluences) {
      const auto smallest = std::min_element(c.begin(), c.end(), [](const auto& a, const auto& b) {
        return a.second < b.second || (a.second == b.second && a.first > b.first);
      });
      const int drop = smallest->first;
      const double w = smallest->second;
      c.erase(smallest);
      auto target = c.end();
      for (int a = body.jointParents[drop]; a >= 0 && target == c.end(); a = body.jointParents[a])
        target = std::find_if(c.begin(), c.end(), [a](const auto& jw) { return jw.first == a; });
      if (target == c.end())  // no influencing ancestor: the nearest influencing descendant
        for (auto it = c.begin(); it != c.end(); ++it)
          if (inSubtree[drop][it->first] && (target == c.end() || inSubtree[target->first][it->first]))
            target = it;
      if (target == c.end()) target = c.begin();
      target->second += w;
    }
    std::stable_sort(c.begin(), c.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
    double sum = 0;
    for (const auto& [j, w] : c)
      sum += w;
    // Drop influences below 0.5 % of the total (they only cost exporters), then renormalise.
    std::erase_if(c, [&](const auto& jw) { return jw.second < 0.005 * sum; });
    sum = 0;
    for (const auto& [j, w] : c)
      sum += w;
    SkinWeights& sw = body.weights[v];
    float total = 0;
    for (std::size_t i = 0; i < c.size(); ++i) {
      sw.joints[i] = static_cast<std::int16_t>(c[i].first);
      sw.weights[i] = static_cast<float>(c[i].second / sum);
      total += sw.weights[i];
    }
    sw.weights[0] += 1.0f - total;  // exact float sum of 1 for exporters that check it
  }
}

// Atlas: one rectangle per skin segment, width proportional to the mean contour perimeter and height to
// the stack length, packed in shelves (tallest first) and scaled into [0,1]^2 with a small margin.
void computeUvs(GenericBody& body) {
  const auto& P = body.skin.positions;
  struct Item {
    int segment;
    double w, h;
  };
  std::vector<Item> items;
  for (const SkinSegment& s : body.segments) {
    if (s.empty()) continue;
    double perimeter = 0, length = 0;
    Vec3 previous = Vec3::Zero();
    for (std::size_t k = 0; k < s.contours.size(); ++k) {
      const auto& c = s.contours[k];
      Vec3 centroid = Vec3::Zero();
      for (std::size_t i = 0; i < c.size(); ++i) {
        perimeter += (P[c[i]] - P[c[(i + 1) % c.size()]]).norm();
        centroid += P[c[i]] / static_cast<double>(c.size());
      }
      if (k > 0) length += (centroid - previous).norm();
      previous = centroid;
    }
    for (std::uint32_t v : s.caps)
      length += (P[v] - previous).norm();
    items.push_back({s.joint, perimeter / s.contours.size(), std::max(length, 0.01)});
  }
  std::vector<Item> order = items;
  std::stable_sort(order.begin(), order.end(), [](const Item& a, const Item& b) { return a.h > b.h; });
  double area = 0;
  for (const Item& it : order)
    area += it.w * it.h;
  const double shelfWidth = std::sqrt(area) * 1.25, gap = 0.01;
  double x = 0, y = 0, shelfHeight = 0, usedWidth = 0;
  std::vector<Eigen::AlignedBox2d> rects(hanim::kJointCount);
  for (const Item& it : order) {
    if (x > 0 && x + it.w > shelfWidth) {
      y += shelfHeight + gap;
      x = 0;
      shelfHeight = 0;
    }
    rects[it.segment] = Eigen::AlignedBox2d(Eigen::Vector2d(x, y), Eigen::Vector2d(x + it.w, y + it.h));
    x += it.w + gap;
    usedWidth = std::max(usedWidth, x);
    shelfHeight = std::max(shelfHeight, it.h);
  }
  const double scale = 0.98 / std::max(usedWidth, y + shelfHeight);
  body.atlasRects.assign(hanim::kJointCount, Eigen::AlignedBox2f());
  for (const Item& it : items) {
    const Eigen::AlignedBox2d& r = rects[it.segment];
    body.atlasRects[it.segment] = Eigen::AlignedBox2f((r.min() * scale).cast<float>() + Vec2f(0.01f, 0.01f),
                                                      (r.max() * scale).cast<float>() + Vec2f(0.01f, 0.01f));
  }
  // (contour, index) of a vertex inside one segment -> UV in that segment's rectangle.
  auto uvIn = [&](int s, int contour, double index) {
    const SkinSegment& sg = body.segments[s];
    const Eigen::AlignedBox2f& r = body.atlasRects[s];
    const double n = sg.contours.front().size();
    const double stack = sg.caps.empty() ? sg.contours.size() - 1.0 : static_cast<double>(sg.contours.size());
    const double u = index / n, v = contour < 0 ? 1.0 : contour / stack;
    return Vec2f(r.min().x() + static_cast<float>(u) * r.sizes().x(),
                 r.min().y() + static_cast<float>(v) * r.sizes().y());
  };
  body.skin.uvs.assign(P.size(), Vec2f::Zero());
  for (std::size_t v = 0; v < P.size(); ++v) {
    const VertexGrid& g = body.grid[v];
    body.skin.uvs[v] = uvIn(g.segment, g.contour,
                            g.contour < 0 ? 0.5 * body.segments[g.segment].contours.front().size() : g.index);
  }
  body.cornerUvs.assign(body.skin.triangles.size() * 3, Vec2f::Zero());
  for (const SkinSegment& sg : body.segments) {
    if (sg.empty()) continue;
    std::map<std::uint32_t, std::pair<int, int>> where;  // first (contour, index) in this segment
    for (std::size_t k = 0; k < sg.contours.size(); ++k)
      for (std::size_t i = 0; i < sg.contours[k].size(); ++i)
        where.emplace(sg.contours[k][i], std::make_pair(static_cast<int>(k), static_cast<int>(i)));
    for (std::uint32_t v : sg.caps)
      where.emplace(v, std::make_pair(-1, 0));
    const int n = static_cast<int>(sg.contours.front().size());
    for (std::uint32_t t : sg.triangles) {
      const Tri& tri = body.skin.triangles[t];
      std::array<std::pair<int, int>, 3> ci;
      bool wraps = false, low = false;
      for (int c = 0; c < 3; ++c) {
        ci[c] = where.at(tri[c]);
        if (ci[c].first >= 0 && ci[c].second == n - 1) wraps = true;
        if (ci[c].first >= 0 && ci[c].second == 0) low = true;
      }
      double ringIndexSum = 0;
      int ringCorners = 0;
      for (int c = 0; c < 3; ++c) {
        if (ci[c].first < 0) continue;
        double index = ci[c].second;
        if (wraps && low && ci[c].second == 0) index = n;  // the contour's closing column
        ci[c].second = static_cast<int>(index);
        ringIndexSum += index;
        ++ringCorners;
      }
      for (int c = 0; c < 3; ++c) {
        const double index = ci[c].first < 0 ? ringIndexSum / std::max(ringCorners, 1) : ci[c].second;
        body.cornerUvs[3 * t + c] = uvIn(sg.joint, ci[c].first, index);
      }
    }
  }
}

Vec3 closestPointOnTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c, Vec3* bary) {
  // Ericson, Real-Time Collision Detection, 5.1.5: Voronoi regions of the triangle.
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  auto result = [&](double u, double v, double w) {
    if (bary) *bary = Vec3(u, v, w);
    return Vec3(u * a + v * b + w * c);
  };
  if (d1 <= 0 && d2 <= 0) return result(1, 0, 0);
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return result(0, 1, 0);
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    return result(1 - v, v, 0);
  }
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return result(0, 0, 1);
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 / (d2 - d6);
    return result(1 - w, 0, w);
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return result(0, 1 - w, w);
  }
  const double denom = 1.0 / (va + vb + vc);
  const double v = vb * denom, w = vc * denom;
  return result(1 - v - w, v, w);
}

// Each site goes to the closest skin point to its default position. Brute force over the triangles,
// skipping those whose bounding box is farther than the nearest vertex (~100 sites, a few ms).
void attachSites(GenericBody& body) {
  const auto& P = body.skin.positions;
  std::vector<Eigen::AlignedBox3d> boxes(body.skin.triangles.size());
  for (std::size_t t = 0; t < boxes.size(); ++t)
    for (int c = 0; c < 3; ++c)
      boxes[t].extend(P[body.skin.triangles[t][c]]);
  body.sites.clear();
  for (std::size_t s = 0; s < hanim::sites().size(); ++s) {
    const Vec3 target = hanim::sites()[s].position;
    BodySite best;
    best.site = static_cast<int>(s);
    double bestDistance = std::numeric_limits<double>::infinity();
    for (const Vec3& p : P)
      bestDistance = std::min(bestDistance, (p - target).squaredNorm());
    bestDistance = bestDistance * (1.0 + 1e-9) + 1e-18;
    for (std::size_t t = 0; t < body.skin.triangles.size(); ++t) {
      if (boxes[t].squaredExteriorDistance(target) > bestDistance) continue;
      const Tri& tri = body.skin.triangles[t];
      Vec3 bary;
      const Vec3 q = closestPointOnTriangle(target, P[tri[0]], P[tri[1]], P[tri[2]], &bary);
      const double d = (q - target).squaredNorm();
      if (d < bestDistance) {
        bestDistance = d;
        best.position = q;
        best.triangle = static_cast<std::uint32_t>(t);
        best.barycentric = bary;
      }
    }
    const Tri& tri = body.skin.triangles[best.triangle];
    int corner = 0;
    best.barycentric.maxCoeff(&corner);
    best.vertex = tri[corner];
    body.sites.push_back(best);
  }
}

}  // namespace station::body::detail
