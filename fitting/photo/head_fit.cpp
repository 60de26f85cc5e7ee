// Head fit: feature and silhouette-extent constraints -> three smooth displacement fields (x, y, z) over the
// neck and head -> applied with a fold guard.
#include "fitting/photo/head_fit.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "fitting/hanim/hanim.h"
#include "fitting/photo/plane_features.h"
#include "fitting/photo/smooth_field.h"

namespace station::photo {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Plane cell of the head, metres (face views: ~0.4 mm per pixel). 2 mm cells for the body views were tried:
// the builtin visitor's head got worse (3.3 -> 3.8 mm).
constexpr double kCell = 0.001;

// The deformed part of the skin: c4 (faded from 0 at its base ring to 1 at its top), c2 and the skull.
struct HeadRegion {
  std::vector<std::uint32_t> vertices;  // moved vertices (fade > 0)
  std::vector<double> fade;             // per vertex of `vertices`, (0, 1]: over c4's contours
  std::vector<std::uint8_t> skull;      // per vertex: 1 on the skull segment (the only constrained vertices)
  std::vector<std::uint32_t> base;      // the c4 base ring, shared with the trunk: never moves
  std::vector<Tri> triangles;           // triangles of c4, c2 and the skull
};

double smoothstep(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

std::optional<HeadRegion> headRegion(const body::GenericBody& g) {
  const auto c4 = hanim::segmentIndex("c4"), c2 = hanim::segmentIndex("c2"),
             skull = hanim::segmentIndex("skull");
  if (!c4 || !c2 || !skull || g.segments[*c4].contours.size() < 2 || g.segments[*skull].empty())
    return std::nullopt;
  std::vector<double> w(g.skin.positions.size(), -1.0);
  for (int s : {*c2, *skull})
    for (std::uint32_t v : g.segments[s].vertices)
      w[v] = 1.0;
  // The fade runs up c4's contours (0 at its base ring, shared with the trunk). Fading over c4 and c2
  // together was tried: the neck then lags the head (neck surface 4.8 -> 5.7 mm on photo_bench).
  const auto& rings = g.segments[*c4].contours;
  for (std::size_t k = 0; k < rings.size(); ++k)
    for (std::uint32_t v : rings[k])
      w[v] = smoothstep(static_cast<double>(k) / static_cast<double>(rings.size() - 1));
  HeadRegion r;
  r.base = rings.front();
  for (std::size_t v = 0; v < w.size(); ++v) {
    if (w[v] <= 0) continue;
    r.vertices.push_back(static_cast<std::uint32_t>(v));
    r.fade.push_back(w[v]);
    r.skull.push_back(g.grid[v].segment == *skull ? 1 : 0);
  }
  for (std::size_t t = 0; t < g.skin.triangles.size(); ++t) {
    const int s = g.triangleSegment[t];
    if (s == *c4 || s == *c2 || s == *skull) r.triangles.push_back(g.skin.triangles[t]);
  }
  return r;
}

// A world plane through the head seen from a camera: a point maps to the plane along its ray from the eye.
struct HeadPlane {
  const CameraModel* camera = nullptr;
  const ImageGray8* mask = nullptr;
  int axis = 0;  // 0: plane z = offset, h = x; 2: plane x = offset, h = z
  double offset = 0, hMin = 0, hMax = 0, yMin = 0, yMax = 0, step = kCell;
  Vec3 eye = Vec3::Zero();
  int k() const { return axis == 0 ? 2 : 0; }
  int hAxis() const { return axis == 0 ? 0 : 2; }
  // World distance moved per plane distance at p's depth (along the view axis).
  double scale(const Vec3& p) const { return std::abs(p[k()] - eye[k()]) / std::abs(offset - eye[k()]); }
  std::optional<Eigen::Vector2d> onPlane(const Vec3& p) const {
    const Vec3 d = p - eye;
    if (std::abs(d[k()]) < 1e-9) return std::nullopt;
    const double t = (offset - eye[k()]) / d[k()];
    if (t <= 0) return std::nullopt;
    const Vec3 q = eye + t * d;
    return Eigen::Vector2d(q[hAxis()], q.y());
  }
  Vec3 world(double h, double y) const { return axis == 0 ? Vec3(h, y, offset) : Vec3(offset, y, h); }
  // True when the plane point projects inside the photo with a margin (the frame does not cut it).
  bool inFrame(double h, double y) const {
    auto px = camera->project(world(h, y));
    return px && px->x() >= 3 && px->y() >= 3 && px->x() <= camera->width - 4 &&
           px->y() <= camera->height - 4;
  }
  PlaneMask photo() const { return resampleMask(*mask, *camera, axis, offset, hMin, hMax, yMin, yMax, step); }
  PlaneMask mesh(const Mesh& m) const {
    return meshOnPlane(m, eye, axis, offset, hMin, hMax, yMin, yMax, step);
  }
};

// Per plane row: the low and high edge (metres along h) of the run containing column hc (or the nearest run
// within 1 cm); NaN where the row has none.
void rowEdges(const PlaneMask& m, double hc, std::vector<double>& lo, std::vector<double>& hi) {
  lo.assign(m.rows, kNaN);
  hi.assign(m.rows, kNaN);
  const int cc = m.colOf(hc), reach = static_cast<int>(0.01 / m.step);
  for (int r = 0; r < m.rows; ++r) {
    int c = -1;
    for (int d = 0; d <= reach && c < 0; ++d) {
      if (m.at(cc + d, r))
        c = cc + d;
      else if (m.at(cc - d, r))
        c = cc - d;
    }
    if (c < 0) continue;
    int a = c, b = c;
    while (m.at(a - 1, r))
      --a;
    while (m.at(b + 1, r))
      ++b;
    lo[r] = m.h0 + a * m.step;
    hi[r] = m.h0 + (b + 1) * m.step;
  }
}

double median(std::vector<double> v) {
  if (v.empty()) return kNaN;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// Photo-minus-mesh discrepancy of one edge per row, cleaned along the height: rows where either edge jumps
// (steeper than 3 against a neighbouring row: ears, hair, the shoulders) are dropped, the rest is replaced by
// the median over +-1 cm (at least 60% of the window usable), and rows farther than 3 mm from that median are
// dropped.
std::vector<double> discrepancy(const std::vector<double>& ep, const std::vector<double>& em, double step) {
  const int n = static_cast<int>(ep.size());
  const double kJump = 3.0 * step, kOutlier = 0.003;  // an edge slope steeper than 3 is a jump
  const int kWindow = std::max(2, static_cast<int>(std::lround(0.01 / step)));
  auto jumps = [&](const std::vector<double>& e, int r) {
    for (int q : {r - 1, r + 1})
      if (q >= 0 && q < n && std::isfinite(e[q]) && std::abs(e[q] - e[r]) > kJump) return true;
    return false;
  };
  std::vector<double> d(n, kNaN), out(n, kNaN);
  for (int r = 0; r < n; ++r)
    if (std::isfinite(ep[r]) && std::isfinite(em[r]) && !jumps(ep, r) && !jumps(em, r)) d[r] = ep[r] - em[r];
  for (int r = 0; r < n; ++r) {
    if (!std::isfinite(d[r])) continue;
    std::vector<double> win;
    for (int q = std::max(0, r - kWindow); q <= std::min(n - 1, r + kWindow); ++q)
      if (std::isfinite(d[q])) win.push_back(d[q]);
    if (win.size() < static_cast<std::size_t>(0.6 * (2 * kWindow + 1))) continue;
    const double m = median(win);
    if (std::abs(d[r] - m) <= kOutlier) out[r] = m;
  }
  return out;
}

// One displacement constraint of one world axis at a vertex.
struct Constraint {
  std::uint32_t vertex = 0;
  double value = 0;
};

struct Constraints {
  std::vector<Constraint> axis[3];
  int features = 0, silhouettes = 0;
  std::vector<std::pair<double, int>> pinned;  // (plane height, edge side) of operator profile points
};

// Plane points of the region's vertices (nullopt where the ray misses the plane).
using Projection = std::vector<std::optional<Eigen::Vector2d>>;
Projection projectRegion(const HeadPlane& plane, const HeadRegion& region, const std::vector<Vec3>& P) {
  Projection out(region.vertices.size());
  for (std::size_t i = 0; i < region.vertices.size(); ++i)
    out[i] = plane.onPlane(P[region.vertices[i]]);
  return out;
}

// The skull vertex (not pinned) whose plane point lies within 2.5 mm of height y and is extreme along h
// (side > 0: largest h, < 0: smallest; side 0: highest point overall).
std::optional<std::uint32_t> rimVertex(const HeadRegion& region, const Projection& proj, double y, int side) {
  std::optional<std::uint32_t> best;
  double bestV = -1e18;
  for (std::size_t i = 0; i < region.vertices.size(); ++i) {
    // The neck (c4, c2) keeps the trunk fit's shape from the body views: constraints on the skull only.
    if (region.fade[i] < 0.999 || !region.skull[i] || !proj[i]) continue;
    const Eigen::Vector2d& q = *proj[i];
    if (side != 0 && std::abs(q.y() - y) > 0.0025) continue;
    const double v = side == 0 ? q.y() : side * q.x();
    if (v > bestV) {
      bestV = v;
      best = region.vertices[i];
    }
  }
  return best;
}

// Profile features of the side view: photo vs the same detector on the mesh's head in the same plane.
void featureConstraints(const HeadPlane& plane, const std::vector<PlaneFeature>& fp, const PlaneMask& mesh,
                        const HeadRegion& region, const Projection& proj, const std::vector<Vec3>& P,
                        double neckY, bool withDepth, double maxMove, Constraints& out,
                        std::vector<std::string>& notes, std::vector<std::string>& handled) {
  const std::vector<PlaneFeature> fm = detectProfileFeatures(mesh, neckY);
  struct Use {
    const char* name;
    int side;  // +1 front edge, -1 back edge, 0 top
  };
  for (const Use u : {Use{"nose_tip", 1}, Use{"lips", 1}, Use{"chin", 1}, Use{"forehead", 1},
                      Use{"top_of_head", 0}, Use{"back_of_head", -1}}) {
    if (std::find(handled.begin(), handled.end(), u.name) != handled.end()) continue;
    const PlaneFeature *p = findFeature(fp, u.name), *m = findFeature(fm, u.name);
    if (!p || !m) {
      notes.push_back(std::string("profile feature ") + u.name +
                      (p ? " not found on the body" : " not in the photo"));
      continue;
    }
    const double probeY = u.side == 0 ? p->hy.y() + 0.003 : p->hy.y();
    const double probeH = p->hy.x() + 0.003 * u.side;
    if (!plane.inFrame(probeH, probeY)) {
      notes.push_back(std::string("profile feature ") + u.name + " at the edge of the frame");
      continue;
    }
    handled.push_back(u.name);  // seen in this view: a backup view does not replace it
    const Eigen::Vector2d delta = p->hy - m->hy;
    const bool operatorPoint = p->confidence >= 1.0;  // placed by hand: trusted twice as far
    if (delta.norm() > (operatorPoint ? 2.0 : 1.0) * maxMove) {
      notes.push_back(std::string("profile feature ") + u.name + " too far from the body's");
      continue;
    }
    auto v = rimVertex(region, proj, m->hy.y(), u.side);
    if (!v) continue;
    const double s = plane.scale(P[*v]);
    // Operator points (confidence 1) keep their depth in every pass and silence the silhouette near them.
    const bool pinned = p->confidence >= 1.0;
    if (pinned && u.side != 0) out.pinned.push_back({p->hy.y(), u.side});
    if (u.side != 0 && (withDepth || pinned)) out.axis[plane.hAxis()].push_back({*v, delta.x() * s});
    if (u.name != std::string("back_of_head")) out.axis[1].push_back({*v, delta.y() * s});
    ++out.features;
  }
}

// Silhouette extents of one view: per sampled height, both edges' discrepancies on their rim vertices.
void extentConstraints(const HeadPlane& plane, const PlaneMask& photo, const PlaneMask& mesh,
                       const HeadRegion& region, const Projection& proj, const std::vector<Vec3>& P,
                       double hc, double neckY, double rowStep, double maxMove, Constraints& out,
                       double skipLo = 1.0, double skipHi = 0.0) {
  std::vector<double> plo, phi, mlo, mhi;
  rowEdges(photo, hc, plo, phi);
  rowEdges(mesh, hc, mlo, mhi);
  for (int r = 0; r < photo.rows; ++r) {
    if (!std::isfinite(plo[r])) continue;
    const double y = photo.yOf(r);
    if (!plane.inFrame(plo[r] - 0.002, y) || !plane.inFrame(phi[r] + 0.002, y) || y < neckY)
      plo[r] = phi[r] = kNaN;
  }
  const std::vector<double> dlo = discrepancy(plo, mlo, photo.step), dhi = discrepancy(phi, mhi, photo.step);
  const int every = std::max(1, static_cast<int>(std::lround(rowStep / photo.step)));
  for (int r = 0; r < photo.rows; r += every) {
    const double y = photo.yOf(r);
    if (y >= skipLo && y <= skipHi) continue;
    for (int side : {-1, 1}) {
      const double d = side > 0 ? dhi[r] : dlo[r];
      const double em = side > 0 ? mhi[r] : mlo[r];
      if (!std::isfinite(d) || std::abs(d) > maxMove) continue;
      bool nearPin = false;
      for (const auto& [py, ps] : out.pinned)
        nearPin = nearPin || (ps == side && std::abs(py - y) < 0.012);
      if (nearPin) continue;
      auto v = rimVertex(region, proj, y, side);
      if (!v) continue;
      auto q = plane.onPlane(P[*v]);
      if (!q || std::abs(q->x() - em) > 0.004) continue;  // the rim vertex is not on this edge
      out.axis[plane.hAxis()].push_back({*v, d * plane.scale(P[*v])});
      ++out.silhouettes;
    }
  }
}

// Solves the three fields and returns the displacement of every region vertex (fade applied); empty when
// nothing was observed.
std::vector<Vec3> displacementOf(const HeadRegion& region, const std::vector<Vec3>& P, const Constraints& c,
                                 double smoothing, double maxMove) {
  std::vector<Vec3> d(region.vertices.size(), Vec3::Zero());
  bool any = false;
  for (int a = 0; a < 3; ++a) {
    if (c.axis[a].empty()) continue;
    // A vertex constrained twice gets the mean.
    std::vector<std::pair<std::uint32_t, std::pair<double, int>>> merged;
    for (const Constraint& k : c.axis[a]) {
      auto it =
          std::find_if(merged.begin(), merged.end(), [&](const auto& m) { return m.first == k.vertex; });
      if (it == merged.end())
        merged.push_back({k.vertex, {k.value, 1}});
      else
        it->second = {it->second.first + k.value, it->second.second + 1};
    }
    std::vector<Vec3> centres;
    std::vector<double> values, smooth;
    for (const auto& [v, acc] : merged) {
      centres.push_back(P[v]);
      values.push_back(acc.first / acc.second);
      smooth.push_back(smoothing);
    }
    for (std::size_t i = 0; i < region.base.size(); i += 2) {
      centres.push_back(P[region.base[i]]);
      values.push_back(0.0);
      smooth.push_back(0.0);
    }
    auto f = SmoothField::fit(centres, values, smooth);
    if (!f) continue;
    for (std::size_t i = 0; i < region.vertices.size(); ++i)
      d[i][a] = region.fade[i] * (*f)(P[region.vertices[i]]);
    any = true;
  }
  if (!any) return {};
  for (Vec3& v : d)
    if (v.norm() > maxMove) v *= maxMove / v.norm();
  return d;
}

// Applies `d` scaled by 1, 1/2, 1/4 ... until no region triangle is turned over against `reference` (the
// shape before the whole fit: passes that each turn a triangle a little must not add up to a fold); returns
// the scale (0: none).
double applyGuarded(const HeadRegion& region, const std::vector<Vec3>& d, std::vector<Vec3>& P,
                    const std::vector<Vec3>& reference, std::size_t& turnedAtFull) {
  const std::vector<Vec3> before = P;
  for (double s = 1.0; s > 1.0 / 40; s *= 0.5) {
    for (std::size_t i = 0; i < region.vertices.size(); ++i)
      P[region.vertices[i]] = before[region.vertices[i]] + s * d[i];
    const std::vector<std::uint8_t> turned = turnedTriangles(region.triangles, reference, P);
    const auto n = static_cast<std::size_t>(std::count(turned.begin(), turned.end(), 1));
    if (s == 1.0) turnedAtFull = n;
    if (n == 0) return s;
  }
  P = before;
  return 0.0;
}

}  // namespace

HeadFitReport fitHead(const body::GenericBody& generic, const HeadViews& views, double neckY,
                      const HeadFitOptions& options, std::vector<Vec3>& P, const ProfileMerge& mergeProfile) {
  HeadFitReport report;
  auto usable = [](const HeadView& v) { return v.camera && v.mask && !v.mask->empty(); };
  // Slots: 0 front, 1 side (the face views), 2 backup front, 3 backup side (the body views).
  const HeadView* view[4] = {&views.front, &views.side, &views.backupFront, &views.backupSide};
  bool use[4];
  for (int i = 0; i < 4; ++i)
    use[i] = usable(*view[i]);
  if (!use[0] && !use[1] && !use[2] && !use[3]) return report;
  if (P.size() != generic.skin.positions.size()) return report;
  const std::optional<HeadRegion> region = headRegion(generic);
  if (!region) {
    report.notes.push_back("the generic body has no c4/c2/skull skin");
    return report;
  }
  const auto skull = *hanim::segmentIndex("skull");
  const std::vector<Vec3> start = P;
  // The planes (through the head's centre, seen by each camera) and the photos on them are set once; the
  // mesh is rasterised onto the same planes after every pass.
  Vec3 centre = Vec3::Zero();
  double yLo = 1e9, yHi = -1e9;
  for (std::uint32_t v : generic.segments[skull].vertices)
    centre += P[v];
  centre /= static_cast<double>(generic.segments[skull].vertices.size());
  for (std::uint32_t v : region->vertices) {
    yLo = std::min(yLo, P[v].y());
    yHi = std::max(yHi, P[v].y());
  }
  HeadPlane plane[4];
  PlaneMask photo[4];
  double framedLo[4] = {1e9, 1e9, 1e9, 1e9}, framedHi[4] = {-1e9, -1e9, -1e9, -1e9};  // heights framed
  std::vector<PlaneFeature> profile[4];
  for (int i = 0; i < 4; ++i) {
    // A backup view is needed only when its face view does not frame the whole head.
    if (i >= 2 && use[i - 2] && framedLo[i - 2] <= yLo && framedHi[i - 2] >= yHi + 0.005) use[i] = false;
    if (!use[i]) continue;
    HeadPlane& p = plane[i];
    p.camera = view[i]->camera;
    p.mask = view[i]->mask;
    p.axis = i % 2 == 0 ? 0 : 2;
    p.offset = p.axis == 0 ? centre.z() : centre.x();
    const double hc = p.axis == 0 ? centre.x() : centre.z();
    p.hMin = hc - 0.17;
    p.hMax = hc + 0.17;
    p.yMin = yLo - 0.03;
    p.yMax = yHi + 0.05;
    p.eye = view[i]->camera->centreWorld();
    photo[i] = p.photo();
    for (double y = p.yMin; y <= p.yMax; y += kCell) {
      if (!p.inFrame(hc, y)) continue;
      framedLo[i] = std::min(framedLo[i], y);
      framedHi[i] = std::max(framedHi[i], y);
    }
    if (i % 2 == 1) profile[i] = detectProfileFeatures(photo[i], neckY);
  }
  if (use[1] && mergeProfile) profile[1] = mergeProfile(photo[1], profile[1]);
  report.profile = use[1] ? profile[1] : profile[3];
  // Compact vertex list of the region's triangles (the base ring included) and the triangles re-indexed.
  std::vector<std::uint32_t> compact;
  std::vector<std::int64_t> slot(P.size(), -1);
  std::vector<Tri> compactTriangles;
  for (const Tri& t : region->triangles) {
    Tri u;
    for (int k = 0; k < 3; ++k) {
      if (slot[t[k]] < 0) {
        slot[t[k]] = static_cast<std::int64_t>(compact.size());
        compact.push_back(t[k]);
      }
      u[k] = static_cast<std::uint32_t>(slot[t[k]]);
    }
    compactTriangles.push_back(u);
  }
  for (int pass = 0; pass <= options.extentPasses; ++pass) {
    Mesh head;  // the region alone (compact): rasterised onto every plane
    head.positions.resize(compact.size());
    for (std::size_t i = 0; i < compact.size(); ++i)
      head.positions[i] = P[compact[i]];
    head.triangles = compactTriangles;
    Constraints c;
    std::vector<std::string> handled;
    for (int i : {1, 0, 3, 2}) {  // side views first (their operator points silence nearby rows)
      if (!use[i]) continue;
      const bool backup = i >= 2;
      // A backup view constrains only the heights its face view does not frame.
      const int primary = i - 2;
      const double skipLo = backup && use[primary] ? framedLo[primary] + 0.005 : 1.0;
      const double skipHi = backup && use[primary] ? framedHi[primary] - 0.005 : 0.0;
      const PlaneMask mesh = plane[i].mesh(head);
      const Projection proj = projectRegion(plane[i], *region, P);
      if (i % 2 == 1)
        featureConstraints(plane[i], profile[i], mesh, *region, proj, P, neckY, pass == 0,
                           options.maxMoveMetres, c, report.notes, handled);
      if (pass > 0) {
        const double hc = plane[i].axis == 0 ? centre.x() : centre.z();
        extentConstraints(plane[i], photo[i], mesh, *region, proj, P, hc, neckY, options.rowStepMetres,
                          options.maxMoveMetres, c, skipLo, skipHi);
      }
    }
    report.featureConstraints += c.features;
    report.silhouetteConstraints += c.silhouettes;
    const std::vector<Vec3> d = displacementOf(*region, P, c, options.smoothingMetres, options.maxMoveMetres);
    if (d.empty()) continue;
    std::size_t turned = 0;
    const std::vector<Vec3> before = P;
    double s = applyGuarded(*region, d, P, start, turned);
    if (s < 0.5 && !c.axis[1].empty()) {
      // The profile features' heights fold the face (a detector pairing nose with lips, an unusual face):
      // the pass again without them, kept when it keeps more of its deformation.
      Constraints flat = c;
      flat.axis[1].clear();
      const std::vector<Vec3> d2 =
          displacementOf(*region, before, flat, options.smoothingMetres, options.maxMoveMetres);
      std::vector<Vec3> P2 = before;
      std::size_t turned2 = 0;
      const double s2 = d2.empty() ? 0.0 : applyGuarded(*region, d2, P2, start, turned2);
      if (s2 > s) {
        P = std::move(P2);
        s = s2;
        report.notes.push_back("pass " + std::to_string(pass) +
                               ": profile heights dropped (they folded the face)");
      }
    }
    report.turnedAtFull = std::max(report.turnedAtFull, turned);
    // The feature pass and the first silhouette pass make the fit; later passes only refine it.
    if (pass <= 1)
      report.minScale = std::min(report.minScale, s);
    else
      report.refineScale = std::min(report.refineScale, s);
    report.applied = report.applied || s > 0;
  }
  for (std::uint32_t v : region->vertices)
    report.maxMoveMetres = std::max(report.maxMoveMetres, (P[v] - start[v]).norm());
  return report;
}

}  // namespace station::photo
