// The generic body's skin grid: positions and topology of every segment's contour stack.
//
// Layout (left side built, right side mirrored x -> -x, see hanim.cpp for why the skeleton is symmetric):
//  - torso tube, 48 points per contour, crotch -> armpit: pelvis, l5, l3, l1, t10, t6;
//  - legs, 28 points: the thigh's first contour is half of the torso's crotch contour plus a 3-point
//    "bridge" through the crotch shared by both thighs (a contour + bridge splits into two contours with
//    no extra triangles); thigh, calf, then the foot bends forward (hindfoot ... forefoot, toe cap);
//  - arms, 20 points: the chest's top contour carries the armpit bridges; the arm's first contour is
//    that bridge plus an arc over the deltoid; upper arm, forearm;
//  - hand, 20 points: the wrist contour splits into the palm and the thumb (5-point arc + 3-point bridge
//    = 8-point thumb contour), the knuckle contour splits into four 8-point fingers with 1-point webs;
//  - yoke/neck/head, 72 points: the yoke's first contour is the chest's front and back arcs plus both
//    deltoid arcs; it rises over the shoulders to the neck base, then neck and head up to a cap at the
//    skull tip. The head carries the face (nose, brow, eyes, lips, chin) and ears as displacements.
// Contours are counter-clockwise about their stack direction; every triangle is outward.
#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <string>
#include <string_view>
#include <utility>

#include "fitting/body/body_internal.h"
#include "fitting/hanim/hanim.h"

namespace station::body::detail {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

int seg(std::string_view name) {
  return *hanim::segmentIndex(name);
}
Vec3 joint(std::string_view name) {
  return hanim::joints()[*hanim::jointIndex(name)].centre;
}
Vec3 site(std::string_view name) {
  return hanim::sites()[*hanim::siteIndex(name)].position;
}

double smoothstep(double e0, double e1, double x) {
  const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}
double spow(double v, double e) {
  return std::copysign(std::pow(std::abs(v), e), v);
}
double gauss(double dx, double sx, double dy, double sy) {
  return std::exp(-(dx * dx) / (sx * sx) - (dy * dy) / (sy * sy));
}
Vec3 lerp(const Vec3& a, const Vec3& b, double t) {
  return a + (b - a) * t;
}

// A smooth function through knots (x increasing): Catmull-Rom, flat outside the knots.
class Curve {
 public:
  Curve(std::initializer_list<double> xs, std::initializer_list<double> ys) : xs_(xs), ys_(ys) {}
  double operator()(double x) const {
    const std::size_t n = xs_.size();
    if (x <= xs_.front()) return ys_.front();
    if (x >= xs_.back()) return ys_.back();
    std::size_t i = 0;
    while (i + 2 < n && x > xs_[i + 1])
      ++i;
    const double t = (x - xs_[i]) / (xs_[i + 1] - xs_[i]);
    const double p0 = ys_[i > 0 ? i - 1 : i], p1 = ys_[i], p2 = ys_[i + 1],
                 p3 = ys_[i + 2 < n ? i + 2 : i + 1];
    // Tangents scaled by the knot spacing so uneven knots do not overshoot.
    const double h = xs_[i + 1] - xs_[i];
    const double m1 = i > 0 ? (p2 - p0) / (xs_[i + 1] - xs_[i - 1]) * h : (p2 - p1);
    const double m2 = i + 2 < n ? (p3 - p1) / (xs_[i + 2] - xs_[i]) * h : (p2 - p1);
    const double t2 = t * t, t3 = t2 * t;
    return (2 * t3 - 3 * t2 + 1) * p1 + (t3 - 2 * t2 + t) * m1 + (-2 * t3 + 3 * t2) * p2 + (t3 - t2) * m2;
  }

 private:
  std::vector<double> xs_, ys_;
};

// A contour's plane: point = centre + R_U(t) cos t U + R_W(t) sin t W, counter-clockwise about U x W.
struct Frame {
  Vec3 centre, u, w;
};
struct Radii {
  double uPos, uNeg, wPos, wNeg;  // extents along +U, -U, +W, -W (m)
  double exponent = 2.0;          // superellipse exponent (2 = ellipse, larger = boxier)
};
Vec3 ringPoint(const Frame& f, const Radii& r, double t) {
  const double c = std::cos(t), s = std::sin(t), e = 2.0 / r.exponent;
  return f.centre + f.u * (spow(c, e) * (c >= 0 ? r.uPos : r.uNeg)) +
         f.w * (spow(s, e) * (s >= 0 ? r.wPos : r.wNeg));
}
// Angle of p in the frame (normalised by the radii), used to carry a first contour's sampling on.
double ringAngle(const Frame& f, const Radii& r, const Vec3& p) {
  const Vec3 d = p - f.centre;
  const double du = d.dot(f.u), dw = d.dot(f.w);
  return std::atan2(dw / (dw >= 0 ? r.wPos : r.wNeg), du / (du >= 0 ? r.uPos : r.uNeg));
}
// Angles of a first contour, unwrapped to increase monotonically.
std::vector<double> unwrappedAngles(const Frame& f, const Radii& r, const std::vector<Vec3>& ring) {
  std::vector<double> a(ring.size());
  for (std::size_t i = 0; i < ring.size(); ++i) {
    a[i] = ringAngle(f, r, ring[i]);
    if (i > 0)
      while (a[i] <= a[i - 1])
        a[i] += 2 * kPi;
  }
  return a;
}
// Sampling angles of contour k: the first contour's angles relaxed towards uniform over `relax` contours.
std::vector<double> relaxedAngles(const std::vector<double>& first, double k, double relax) {
  const std::size_t n = first.size();
  const double s = relax <= 0 ? 1.0 : smoothstep(0.0, relax, k);
  std::vector<double> a(n);
  for (std::size_t i = 0; i < n; ++i)
    a[i] = first[i] + s * (first[0] + 2 * kPi * i / n - first[i]);
  return a;
}

class Builder {
 public:
  explicit Builder(GenericBody& body) : b_(body) {}

  std::uint32_t vertex(const Vec3& p) {
    b_.skin.positions.push_back(p);
    b_.grid.push_back({});
    b_.regions.push_back(Region::kSkin);
    mirror_.push_back(kNone);
    return static_cast<std::uint32_t>(b_.skin.positions.size() - 1);
  }
  std::vector<std::uint32_t> vertices(const std::vector<Vec3>& ps) {
    std::vector<std::uint32_t> out;
    for (const Vec3& p : ps)
      out.push_back(vertex(p));
    return out;
  }
  const Vec3& pos(std::uint32_t v) const { return b_.skin.positions[v]; }
  std::vector<Vec3> positions(const std::vector<std::uint32_t>& ring) const {
    std::vector<Vec3> out;
    for (std::uint32_t v : ring)
      out.push_back(pos(v));
    return out;
  }
  void setMirror(std::uint32_t a, std::uint32_t b) {
    mirror_[a] = b;
    mirror_[b] = a;
  }
  std::uint32_t mirrorOf(std::uint32_t v) const { return mirror_[v]; }

  // A symmetric contour of n points from its left half (indices 0..n/2, 0 and n/2 on the mid-plane):
  // the right half is mirrored so that index n-i is the twin of index i.
  std::vector<std::uint32_t> symmetricRing(const std::vector<std::uint32_t>& leftHalf, std::size_t n) {
    std::vector<std::uint32_t> ring(n);
    for (std::size_t i = 0; i <= n / 2; ++i)
      ring[i] = leftHalf[i];
    for (std::size_t i = 1; i < n / 2; ++i) {
      std::uint32_t twin = mirror_[leftHalf[i]];
      if (twin == kNone) {
        const Vec3& p = pos(leftHalf[i]);
        twin = vertex(Vec3(-p.x(), p.y(), p.z()));
        setMirror(leftHalf[i], twin);
      }
      ring[n - i] = twin;
    }
    mirror_[ring[0]] = ring[0];
    mirror_[ring[n / 2]] = ring[n / 2];
    return ring;
  }
  // Snaps a left-half point set to the mid-plane where it should be exactly on it.
  static void centreX(std::vector<Vec3>& half) {
    half.front().x() = 0.0;
    half.back().x() = 0.0;
  }

  // Appends a contour to segment s and stitches it to the segment's previous contour.
  void contour(int s, const std::vector<std::uint32_t>& ring) {
    SkinSegment& sg = b_.segments[s];
    const int k = static_cast<int>(sg.contours.size());
    for (std::size_t i = 0; i < ring.size(); ++i) {
      VertexGrid& g = b_.grid[ring[i]];
      if (g.segment < 0)
        g = {static_cast<std::int16_t>(s), static_cast<std::int16_t>(k), static_cast<std::int16_t>(i)};
    }
    if (k > 0) {
      const std::vector<std::uint32_t>& a = sg.contours.back();
      const std::size_t n = a.size();
      for (std::size_t j = 0; j < n; ++j) {
        const std::uint32_t a0 = a[j], a1 = a[(j + 1) % n], c0 = ring[j], c1 = ring[(j + 1) % n];
        // Split each quad along its shorter diagonal (better triangles; same orientation either way).
        if ((pos(a0) - pos(c1)).squaredNorm() <= (pos(a1) - pos(c0)).squaredNorm()) {
          triangle(s, a0, a1, c1);
          triangle(s, a0, c1, c0);
        } else {
          triangle(s, a0, a1, c0);
          triangle(s, a1, c1, c0);
        }
      }
    }
    sg.contours.push_back(ring);
  }
  // Closes segment s's last contour with a fan to a new apex vertex.
  std::uint32_t cap(int s, const Vec3& apex) {
    SkinSegment& sg = b_.segments[s];
    const std::uint32_t v = vertex(apex);
    b_.grid[v] = {static_cast<std::int16_t>(s), -1, 0};
    const std::vector<std::uint32_t>& a = sg.contours.back();
    for (std::size_t j = 0; j < a.size(); ++j)
      triangle(s, a[j], a[(j + 1) % a.size()], v);
    sg.caps.push_back(v);
    return v;
  }
  void triangle(int s, std::uint32_t a, std::uint32_t bb, std::uint32_t c) {
    b_.skin.triangles.push_back(Tri(a, bb, c));
    b_.triangleSegment.push_back(s);
  }

  // Mirrors everything built for the left limb since (firstVertex, firstTriangle) onto the right side:
  // new twin vertices, contours of the mirror segments (reversed, index 0 kept), flipped triangles.
  void mirrorLimb(std::uint32_t firstVertex, std::size_t firstTriangle,
                  const std::vector<int>& leftSegments) {
    const std::uint32_t lastVertex = static_cast<std::uint32_t>(b_.skin.positions.size());
    for (std::uint32_t v = firstVertex; v < lastVertex; ++v) {
      const Vec3 p = pos(v);
      const std::uint32_t t = vertex(Vec3(-p.x(), p.y(), p.z()));
      setMirror(v, t);
    }
    for (int s : leftSegments) {
      const int r = hanim::joints()[s].mirror;
      for (const std::vector<std::uint32_t>& c : b_.segments[s].contours) {
        const std::size_t n = c.size();
        std::vector<std::uint32_t> m(n);
        for (std::size_t i = 0; i < n; ++i)
          m[i] = mirror_[c[(n - i) % n]];
        b_.segments[r].contours.push_back(m);
      }
      for (std::uint32_t v : b_.segments[s].caps)
        b_.segments[r].caps.push_back(mirror_[v]);
    }
    for (std::uint32_t v = firstVertex; v < lastVertex; ++v) {
      const VertexGrid& g = b_.grid[v];
      const std::int16_t n =
          g.contour >= 0 ? static_cast<std::int16_t>(b_.segments[g.segment].contours[g.contour].size()) : 1;
      b_.grid[mirror_[v]] = {static_cast<std::int16_t>(hanim::joints()[g.segment].mirror), g.contour,
                             static_cast<std::int16_t>(g.contour >= 0 ? (n - g.index) % n : 0)};
    }
    const std::size_t lastTriangle = b_.skin.triangles.size();
    for (std::size_t t = firstTriangle; t < lastTriangle; ++t) {
      const Tri tri = b_.skin.triangles[t];
      triangle(hanim::joints()[b_.triangleSegment[t]].mirror, mirror_[tri[0]], mirror_[tri[2]],
               mirror_[tri[1]]);
    }
  }

  GenericBody& body() { return b_; }

 private:
  GenericBody& b_;
  std::vector<std::uint32_t> mirror_;
};

// ---------------------------------------------------------------------------------------------------
// Torso: y from the crotch contour to the armpit contour. Extents from the H-Anim sites: trochanterion
// (hip width), iliocristale, asis, navel, rib10, substernale, thelion, psis, waist_preferred_post.
constexpr int kTorsoPoints = 48;
const Curve kTorsoHalfWidth({0.845, 0.88, 0.92, 0.98, 1.05, 1.10, 1.16, 1.22, 1.30, 1.36, 1.39, 1.405},
                            {0.163, 0.170, 0.169, 0.160, 0.150, 0.139, 0.138, 0.141, 0.144, 0.143, 0.146,
                             0.150});
const Curve kTorsoFront({0.845, 0.92, 1.00, 1.10, 1.19, 1.30, 1.36, 1.405},
                        {0.070, 0.092, 0.106, 0.100, 0.104, 0.108, 0.100, 0.092});
const Curve kTorsoBack({0.845, 0.90, 0.98, 1.05, 1.09, 1.19, 1.30, 1.36, 1.405},
                       {0.100, 0.112, 0.114, 0.110, 0.106, 0.108, 0.114, 0.118, 0.116});

// Angle of torso contour point j (0 = front mid-line, increasing towards +x, 24 = back mid-line).
// j 10 and 14 are the front and back armpit points, 11..13 the armpit bridge.
double torsoAngle(int j) {
  const double front = 86.0, back = 112.0;
  double deg;
  if (j <= 10)
    deg = front * j / 10.0;
  else if (j <= 14)
    deg = front + (back - front) * (j - 10) / 4.0;
  else
    deg = back + (180.0 - back) * (j - 14) / 10.0;
  return deg * kPi / 180.0;
}

Vec3 torsoPoint(double y, double a) {
  const Frame f{Vec3(0, y, 0), Vec3::UnitZ(), Vec3::UnitX()};
  const double n = 2.5 + 0.4 * smoothstep(1.10, 0.88, y);  // boxy chest, boxier hips
  Vec3 p = ringPoint(f, {kTorsoFront(y), kTorsoBack(y), kTorsoHalfWidth(y), kTorsoHalfWidth(y), n}, a);
  const double x = p.x(), front = smoothstep(0.0, 0.35, std::cos(a)),
               back = smoothstep(0.0, 0.35, -std::cos(a));
  p.z() += front * 0.026 * gauss(x - 0.088, 0.05, y - 1.33, 0.045);   // pectorals (thelion z = 0.12)
  p.z() += front * 0.006 * gauss(x, 0.07, y - 1.03, 0.05);            // lower belly
  p.z() -= back * 0.030 * gauss(x - 0.072, 0.055, y - 0.905, 0.055);  // buttocks
  p.z() += back * 0.010 * gauss(x, 0.014, y - 0.90, 0.07);            // gluteal cleft
  p.z() -= back * 0.008 * gauss(x - 0.065, 0.04, y - 1.35, 0.05);     // shoulder blades
  p.z() += back * 0.004 * gauss(x, 0.012, y - 1.2, 0.15);             // spine groove
  return p;
}

struct Torso {
  std::vector<std::vector<std::uint32_t>> rings;  // bottom (crotch) .. top (armpit)
  std::vector<std::uint32_t> crotchBridge;        // 3 points, front to back, on the mid-plane
};

Torso buildTorso(Builder& bld) {
  const std::vector<double> ys = {0.845, 0.87, 0.90, 0.93, 0.96,  0.99,  1.02,  1.05,  1.075, 1.10, 1.125,
                                  1.155, 1.19, 1.22, 1.25, 1.285, 1.315, 1.345, 1.375, 1.39,  1.405};
  // Segment of each contour band: (segment, index of its last contour).
  const std::vector<std::pair<int, int>> parts = {{seg("pelvis"), 7}, {seg("l5"), 10},  {seg("l3"), 12},
                                                  {seg("l1"), 15},    {seg("t10"), 18}, {seg("t6"), 20}};
  Torso torso;
  const Vec3 axAnt = site("l_axilla_ant"), axPost = site("l_axilla_post");
  for (std::size_t k = 0; k < ys.size(); ++k) {
    std::vector<Vec3> half;
    for (int j = 0; j <= kTorsoPoints / 2; ++j)
      half.push_back(torsoPoint(ys[k], torsoAngle(j)));
    if (k + 1 == ys.size()) {
      // The armpit contour: the front and back armpit folds and a bridge through the armpit vault.
      half[10] = axAnt;
      half[14] = axPost;
      for (int j = 11; j <= 13; ++j) {
        const double t = (j - 10) / 4.0;
        half[j] = lerp(axAnt, axPost, t) + Vec3(-0.004, 0.010, 0.0) * std::sin(kPi * t);
      }
      for (int j = 7; j <= 9; ++j)
        half[j] =
            lerp(half[j], torsoPoint(ys[k] + 0.005, torsoAngle(j)) + Vec3(0.012 * (j - 6) / 3.0, 0, 0), 1.0);
    }
    Builder::centreX(half);
    torso.rings.push_back(bld.symmetricRing(bld.vertices(half), kTorsoPoints));
  }
  std::size_t part = 0;
  for (std::size_t k = 0; k < torso.rings.size(); ++k) {
    while (static_cast<int>(k) > parts[part].second)
      ++part;
    bld.contour(parts[part].first, torso.rings[k]);
    if (part + 1 < parts.size() && static_cast<int>(k) == parts[part].second)
      bld.contour(parts[part + 1].first, torso.rings[k]);
  }
  // Crotch bridge: from just behind the front mid-line point, under the crotch, to the back.
  const Vec3 front = bld.pos(torso.rings[0][0]), back = bld.pos(torso.rings[0][kTorsoPoints / 2]);
  const Vec3 crotch = site("crotch");
  const std::vector<Vec3> bridge = {
      Vec3(0, 0.5 * (front.y() + crotch.y()), 0.5 * (front.z() + crotch.z()) + 0.004),
      Vec3(0, crotch.y() - 0.004, 0.5 * (crotch.z() + back.z())),
      Vec3(0, 0.5 * (back.y() + crotch.y()) - 0.004, back.z() * 0.75)};
  for (const Vec3& p : bridge) {
    const std::uint32_t v = bld.vertex(p);
    bld.setMirror(v, v);
    torso.crotchBridge.push_back(v);
  }
  return torso;
}

// ---------------------------------------------------------------------------------------------------
// Leg (left): centre line and four extents per height; knee crease, femoral epicondyles, malleoli.
constexpr int kLegPoints = 28;
const Curve kLegX({0.10, 0.25, 0.36, 0.487, 0.60, 0.72, 0.80, 0.85},
                  {0.110, 0.108, 0.106, 0.103, 0.098, 0.094, 0.092, 0.090});
const Curve kLegZ({0.10, 0.20, 0.30, 0.40, 0.487, 0.60, 0.72, 0.80, 0.85},
                  {-0.065, -0.05, -0.035, -0.008, 0.012, 0.012, 0.005, 0.0, -0.005});
const Curve kLegLat({0.10, 0.15, 0.20, 0.25, 0.30, 0.36, 0.42, 0.487, 0.55, 0.62, 0.70, 0.78, 0.85},
                    {0.030, 0.030, 0.034, 0.040, 0.046, 0.050, 0.050, 0.057, 0.062, 0.070, 0.078, 0.084,
                     0.085});
const Curve kLegMed({0.10, 0.15, 0.20, 0.25, 0.30, 0.36, 0.42, 0.487, 0.55, 0.62, 0.70, 0.78, 0.85},
                    {0.026, 0.027, 0.030, 0.036, 0.042, 0.046, 0.045, 0.052, 0.055, 0.061, 0.069, 0.078,
                     0.082});
const Curve kLegFront({0.10, 0.15, 0.20, 0.25, 0.30, 0.36, 0.42, 0.487, 0.55, 0.62, 0.70, 0.78, 0.85},
                      {0.032, 0.032, 0.034, 0.036, 0.038, 0.040, 0.045, 0.055, 0.060, 0.066, 0.074, 0.080,
                       0.082});
const Curve kLegBack({0.10, 0.15, 0.20, 0.25, 0.30, 0.36, 0.42, 0.487, 0.55, 0.62, 0.70, 0.78, 0.85},
                     {0.038, 0.036, 0.040, 0.050, 0.062, 0.068, 0.062, 0.043, 0.052, 0.064, 0.075, 0.085,
                      0.090});

Frame legFrame(double y) {
  return {Vec3(kLegX(y), y, kLegZ(y)), Vec3::UnitZ(), -Vec3::UnitX()};
}
Radii legRadii(double y) {
  return {kLegFront(y), kLegBack(y), kLegMed(y), kLegLat(y), 2.1};
}

// Foot (left): bends forward around the x axis below the ankle (heel on the outside of the bend), then
// runs forward to the toes. Parameter: bend angle for the first rings, then z.
struct FootRing {
  Frame frame;
  Radii radii;
};
FootRing footBend(double phiDeg) {
  const double phi = phiDeg * kPi / 180.0, radius = 0.065;
  const Vec3 centreOfBend(0, 0.10, -0.065 + radius);
  const Vec3 w(0, std::sin(phi), std::cos(phi));
  const Curve x({0, 36, 90}, {0.110, 0.106, 0.111});
  const Curve lat({0, 90}, {0.030, 0.042}), med({0, 90}, {0.026, 0.038}), up({0, 90}, {0.032, 0.036});
  const Curve down({0, 18, 36, 54, 72, 90}, {0.038, 0.058, 0.070, 0.058, 0.040, 0.035});
  Vec3 c = centreOfBend - radius * w;
  c.x() = x(phiDeg);
  return {{c, w, -Vec3::UnitX()},
          {up(phiDeg), down(phiDeg), med(phiDeg), lat(phiDeg), 2.1 + 0.6 * phiDeg / 90.0}};
}
FootRing footStraight(double z) {
  const Curve x({0.0, 0.076, 0.136}, {0.111, 0.126, 0.135});
  const Curve y({0.0, 0.037, 0.076, 0.110, 0.136}, {0.035, 0.033, 0.028, 0.022, 0.016});
  const Curve lat({0.0, 0.037, 0.076, 0.094, 0.110, 0.124, 0.136},
                  {0.042, 0.047, 0.052, 0.050, 0.045, 0.036, 0.024});
  const Curve med({0.0, 0.037, 0.076, 0.094, 0.110, 0.124, 0.136},
                  {0.038, 0.043, 0.048, 0.047, 0.042, 0.034, 0.022});
  const Curve up({0.0, 0.037, 0.076, 0.094, 0.110, 0.124, 0.136},
                 {0.036, 0.031, 0.022, 0.016, 0.013, 0.011, 0.009});
  const double yc = y(z);
  return {{Vec3(x(z), yc, z), Vec3::UnitY(), -Vec3::UnitX()}, {up(z), yc, med(z), lat(z), 2.7}};
}

void buildLeftLeg(Builder& bld, const Torso& torso) {
  // First thigh contour: front mid-line, crotch bridge, back mid-line, then the torso's left half
  // from back to front (counter-clockwise seen from below).
  std::vector<std::uint32_t> ring0 = {torso.rings[0][0]};
  for (std::uint32_t v : torso.crotchBridge)
    ring0.push_back(v);
  for (int j = kTorsoPoints / 2; j >= 1; --j)
    ring0.push_back(torso.rings[0][j]);
  const int thigh = seg("l_thigh"), calf = seg("l_calf"), hind = seg("l_hindfoot"),
            midProx = seg("l_midproximal"), midDist = seg("l_middistal"), fore = seg("l_forefoot");
  const double yTop = 0.84;
  const std::vector<double> angles0 = unwrappedAngles(legFrame(yTop), legRadii(yTop), bld.positions(ring0));
  const std::vector<double> thighYs = {0.81, 0.775, 0.74, 0.70, 0.66, 0.62, 0.58, 0.545, 0.515, 0.487};
  const std::vector<double> calfYs = {0.46, 0.435, 0.40, 0.36, 0.32, 0.28, 0.24, 0.20, 0.165, 0.13, 0.10};
  bld.contour(thigh, ring0);
  double k = 0;
  auto legRing = [&](double y) {
    k += 1;
    const std::vector<double> a = relaxedAngles(angles0, k, 4.0);
    std::vector<Vec3> ps;
    for (double t : a)
      ps.push_back(ringPoint(legFrame(y), legRadii(y), t));
    return bld.vertices(ps);
  };
  for (double y : thighYs)
    bld.contour(thigh, legRing(y));
  bld.contour(calf, bld.body().segments[thigh].contours.back());
  for (double y : calfYs)
    bld.contour(calf, legRing(y));
  const std::vector<double> uniform = relaxedAngles(angles0, 1, 0.0);
  auto footRing = [&](const FootRing& fr) {
    std::vector<Vec3> ps;
    for (double t : uniform)
      ps.push_back(ringPoint(fr.frame, fr.radii, t));
    return bld.vertices(ps);
  };
  bld.contour(hind, bld.body().segments[calf].contours.back());
  for (double phi : {18.0, 36.0, 54.0})
    bld.contour(hind, footRing(footBend(phi)));
  bld.contour(midProx, bld.body().segments[hind].contours.back());
  for (double phi : {72.0, 90.0})
    bld.contour(midProx, footRing(footBend(phi)));
  for (double z : {0.018, 0.037})
    bld.contour(midProx, footRing(footStraight(z)));
  bld.contour(midDist, bld.body().segments[midProx].contours.back());
  for (double z : {0.057, 0.076})
    bld.contour(midDist, footRing(footStraight(z)));
  bld.contour(fore, bld.body().segments[midDist].contours.back());
  for (double z : {0.094, 0.110, 0.124, 0.136})
    bld.contour(fore, footRing(footStraight(z)));
  const Vec3 tip = site("l_forefoot_tip");
  bld.cap(fore, Vec3(0.135, 0.012, std::max(tip.z(), 0.146)));
}

// ---------------------------------------------------------------------------------------------------
// Arm (left), hand, thumb and fingers.
constexpr int kArmPoints = 20;
const Curve kArmLat({0.8663, 0.90, 0.95, 1.00, 1.05, 1.1357, 1.20, 1.26, 1.32, 1.38, 1.41},
                    {0.019, 0.022, 0.027, 0.031, 0.034, 0.033, 0.037, 0.041, 0.044, 0.048, 0.051});
const Curve kArmMed({0.8663, 0.90, 0.95, 1.00, 1.05, 1.1357, 1.20, 1.26, 1.32, 1.38, 1.41},
                    {0.017, 0.020, 0.025, 0.029, 0.032, 0.031, 0.035, 0.039, 0.041, 0.043, 0.045});
const Curve kArmFront({0.8663, 0.90, 0.95, 1.00, 1.05, 1.1357, 1.20, 1.26, 1.32, 1.38, 1.41},
                      {0.027, 0.029, 0.032, 0.035, 0.037, 0.035, 0.039, 0.043, 0.045, 0.048, 0.050});
const Curve kArmBack({0.8663, 0.90, 0.95, 1.00, 1.05, 1.1357, 1.20, 1.26, 1.32, 1.38, 1.41},
                     {0.026, 0.028, 0.031, 0.034, 0.036, 0.042, 0.040, 0.042, 0.044, 0.048, 0.050});

Vec3 armCentre(double y) {
  const Vec3 sh = joint("l_shoulder"), el = joint("l_elbow"), wr = joint("l_wrist");
  if (y >= el.y()) return lerp(el, sh, std::min(1.0, (y - el.y()) / (sh.y() - el.y())));
  return lerp(wr, el, (y - wr.y()) / (el.y() - wr.y()));
}
Frame armFrame(double y) {
  Vec3 c = armCentre(y);
  c.y() = y;
  return {c, Vec3::UnitZ(), -Vec3::UnitX()};
}
Radii armRadii(double y) {
  return {kArmFront(y), kArmBack(y), kArmMed(y), kArmLat(y), 2.0 + 0.4 * smoothstep(0.95, 0.8663, y)};
}

// One finger: chain of joint names (knuckle .. distal) and its tip site; base radius.
struct Finger {
  const char* j1;
  const char* j2;
  const char* j3;
  const char* tip;
  double radius;
};

// Builds a finger tube from its first contour: proximal, middle, distal segments, fingertip cap.
void buildFinger(Builder& bld, const Finger& f, const std::vector<std::uint32_t>& ring0) {
  const Vec3 p1 = joint(f.j1), p2 = joint(f.j2), p3 = joint(f.j3), tip = site(f.tip);
  const std::string_view n1 = hanim::joints()[*hanim::jointIndex(f.j1)].segment;
  const std::string_view n2 = hanim::joints()[*hanim::jointIndex(f.j2)].segment;
  const std::string_view n3 = hanim::joints()[*hanim::jointIndex(f.j3)].segment;
  // Centre line as a function of y (fingers hang down in the default pose).
  auto centre = [&](double y) {
    if (y >= p2.y()) return lerp(p2, p1, (y - p2.y()) / (p1.y() - p2.y()));
    if (y >= p3.y()) return lerp(p3, p2, (y - p3.y()) / (p2.y() - p3.y()));
    return lerp(tip, p3, (y - tip.y()) / (p3.y() - tip.y()));
  };
  const std::vector<Vec3> first = bld.positions(ring0);
  Vec3 c0 = Vec3::Zero();
  for (const Vec3& p : first)
    c0 += p / static_cast<double>(first.size());
  const Radii r0{f.radius * 1.2, f.radius * 1.2, f.radius * 1.2, f.radius * 1.2, 2.0};
  const std::vector<double> angles0 = unwrappedAngles({c0, Vec3::UnitZ(), -Vec3::UnitX()}, r0, first);
  double k = 0;
  auto ring = [&](double y, double radius) {
    k += 1;
    const std::vector<double> a = relaxedAngles(angles0, k, 2.0);
    Vec3 c = centre(y);
    c.y() = y;
    std::vector<Vec3> ps;
    // Slightly flatter on the palm/back axis than across the finger.
    for (double t : a)
      ps.push_back(ringPoint({c, Vec3::UnitZ(), -Vec3::UnitX()},
                             {radius, radius, radius * 0.92, radius * 0.92, 2.0}, t));
    return bld.vertices(ps);
  };
  const double y0 = c0.y(), r = f.radius;
  const int s1 = seg(n1), s2 = seg(n2), s3 = seg(n3);
  bld.contour(s1, ring0);
  const double y1 = std::min(y0 - 0.008, p1.y() - 0.012);
  bld.contour(s1, ring(y1, r));
  bld.contour(s1, ring(0.5 * (y1 + p2.y()), r * 0.95));
  bld.contour(s1, ring(p2.y(), r * 0.9));
  bld.contour(s2, bld.body().segments[s1].contours.back());
  bld.contour(s2, ring(0.5 * (p2.y() + p3.y()), r * 0.88));
  bld.contour(s2, ring(p3.y(), r * 0.84));
  bld.contour(s3, bld.body().segments[s2].contours.back());
  for (double t : {0.35, 0.65, 0.87})
    bld.contour(s3, ring(p3.y() + t * (tip.y() - p3.y()), r * (0.82 - 0.5 * t * t)));
  bld.cap(s3, tip);
}

void buildThumb(Builder& bld, const std::vector<std::uint32_t>& ring0) {
  const Vec3 p2 = joint("l_thumb2"), p3 = joint("l_thumb3"), tip = site("l_thumb_distal_tip");
  const std::vector<Vec3> first = bld.positions(ring0);
  Vec3 c0 = Vec3::Zero();
  for (const Vec3& p : first)
    c0 += p / static_cast<double>(first.size());
  // Stack direction (forward and a little down, out of the hand's front edge); U towards +x (back of hand).
  auto frameAt = [](const Vec3& c, const Vec3& dir) {
    const Vec3 d = dir.normalized();
    const Vec3 u = (Vec3::UnitX() - Vec3::UnitX().dot(d) * d).normalized();
    return Frame{c, u, d.cross(u)};
  };
  const Frame f0 = frameAt(c0, p2 - c0);
  const double r = 0.0115;
  const std::vector<double> angles0 = unwrappedAngles(f0, {r, r, r, r, 2.0}, first);
  double k = 0;
  auto ring = [&](const Vec3& c, const Vec3& dir, double radius) {
    k += 1;
    const std::vector<double> a = relaxedAngles(angles0, k, 2.0);
    std::vector<Vec3> ps;
    for (double t : a)
      ps.push_back(ringPoint(frameAt(c, dir), {radius * 0.9, radius * 0.9, radius, radius, 2.0}, t));
    return bld.vertices(ps);
  };
  const int s1 = seg("l_thumb_metacarpal"), s2 = seg("l_thumb_proximal"), s3 = seg("l_thumb_distal");
  bld.contour(s1, ring0);
  for (double t : {0.3, 0.65})
    bld.contour(s1, ring(lerp(c0, p2, t), p2 - c0, r * 1.08));
  bld.contour(s1, ring(p2, p3 - c0, r * 0.98));
  bld.contour(s2, bld.body().segments[s1].contours.back());
  bld.contour(s2, ring(lerp(p2, p3, 0.5), p3 - p2, r * 0.92));
  bld.contour(s2, ring(p3, tip - p2, r * 0.88));
  bld.contour(s3, bld.body().segments[s2].contours.back());
  for (double t : {0.35, 0.65, 0.87})
    bld.contour(s3, ring(lerp(p3, tip, t), tip - p3, r * (0.86 - 0.5 * t * t)));
  bld.cap(s3, tip);
}

// The left arm; returns the 15 deltoid-arc vertices (front to back) that the yoke's first contour uses.
std::vector<std::uint32_t> buildLeftArm(Builder& bld, const Torso& torso) {
  const std::vector<std::uint32_t>& top = torso.rings.back();
  const int upper = seg("l_upperarm"), fore = seg("l_forearm"), hand = seg("l_hand");
  const double yTop = 1.41;
  // Arc over the deltoid from the back armpit point around the outside to the front armpit point.
  const Frame f0 = armFrame(yTop);
  const Radii r0 = armRadii(yTop);
  const double aFront = ringAngle(f0, r0, bld.pos(top[10])), aBack = ringAngle(f0, r0, bld.pos(top[14]));
  const double aEnd = aFront + 2 * kPi;
  std::vector<std::uint32_t> arc;
  for (int i = 1; i <= 15; ++i) {
    const double t = aBack + (aEnd - aBack) * i / 16.0;
    Vec3 p = ringPoint(f0, r0, t);
    p.y() += 0.006 * std::max(0.0, -std::sin(t));  // the top of the deltoid sits a little higher laterally
    arc.push_back(bld.vertex(p));
  }
  std::vector<std::uint32_t> ring0 = {top[10], top[11], top[12], top[13], top[14]};
  ring0.insert(ring0.end(), arc.begin(), arc.end());
  const std::vector<double> angles0 = unwrappedAngles(f0, r0, bld.positions(ring0));
  double k = 0;
  auto armRing = [&](double y) {
    k += 1;
    const std::vector<double> a = relaxedAngles(angles0, k, 3.0);
    std::vector<Vec3> ps;
    for (double t : a)
      ps.push_back(ringPoint(armFrame(y), armRadii(y), t));
    return bld.vertices(ps);
  };
  bld.contour(upper, ring0);
  for (double y : {1.38, 1.345, 1.31, 1.275, 1.24, 1.205, 1.17, 1.1357})
    bld.contour(upper, armRing(y));
  bld.contour(fore, bld.body().segments[upper].contours.back());
  for (double y : {1.105, 1.07, 1.035, 1.0, 0.965, 0.93, 0.895, 0.8663})
    bld.contour(fore, armRing(y));

  // Thumb split at the wrist contour: its 5 front points (indices 16..19, 0) plus a 3-point bridge below.
  const std::vector<std::uint32_t> wrist = bld.body().segments[fore].contours.back();
  const Vec3 d = bld.pos(wrist[16]), p = bld.pos(wrist[0]);
  const double yb = 0.5 * (d.y() + p.y());
  std::vector<std::uint32_t> bridge;
  for (int i = 1; i <= 3; ++i) {
    const double t = i / 4.0;
    Vec3 q = lerp(d, p, t);
    q.y() = yb - 0.030 * std::sin(kPi * t) - 0.006;
    q.z() += 0.005 * std::sin(kPi * t);
    bridge.push_back(bld.vertex(q));
  }
  std::vector<std::uint32_t> palm0(wrist.begin(), wrist.begin() + 17);  // indices 0..16
  palm0.insert(palm0.end(), bridge.begin(), bridge.end());
  const std::vector<std::uint32_t> thumb0 = {wrist[17], wrist[18], wrist[19], wrist[0],
                                             bridge[2], bridge[1], bridge[0], wrist[16]};

  // Knuckle contour (20 points) laid out around the four finger bases with webs between them.
  const Vec3 c1 = joint("l_index1"), c2 = joint("l_middle1"), c3 = joint("l_ring1"), c4 = joint("l_pinky1");
  const double yk = 0.776, half = 0.0125;
  auto web = [&](const Vec3& a, const Vec3& b, double dx) {
    return Vec3(0.5 * (a.x() + b.x()) + dx, yk, 0.5 * (a.z() + b.z()));
  };
  auto around = [&](const Vec3& c, double deg) {
    const double t = deg * kPi / 180.0;
    return Vec3(c.x() - half * std::sin(t), yk, c.z() + half * std::cos(t));
  };
  const Vec3 wpIm = web(c1, c2, -half), wbIm = web(c1, c2, half), wpMr = web(c2, c3, -half),
             wbMr = web(c2, c3, half), wpRp = web(c3, c4, -half), wbRp = web(c3, c4, half);
  std::vector<Vec3> kp = {around(c1, 1),
                          around(c1, 46),
                          around(c1, 91),
                          wpIm,
                          Vec3(c2.x() - half, yk, c2.z()),
                          wpMr,
                          Vec3(c3.x() - half, yk, c3.z()),
                          wpRp};
  const double pa =
      ringAngle({c4, Vec3::UnitZ(), -Vec3::UnitX()}, {half, half, half, half, 2}, wpRp) * 180 / kPi;
  double pb = ringAngle({c4, Vec3::UnitZ(), -Vec3::UnitX()}, {half, half, half, half, 2}, wbRp) * 180 / kPi;
  while (pb <= pa)
    pb += 360.0;
  for (int i = 1; i <= 5; ++i)
    kp.push_back(around(c4, pa + (pb - pa) * i / 6.0));
  for (const Vec3& q : {wbRp, Vec3(c3.x() + half, yk, c3.z()), wbMr, Vec3(c2.x() + half, yk, c2.z()), wbIm,
                        around(c1, -89), around(c1, -44)})
    kp.push_back(q);
  // Palm contours: straight blends from the palm's first contour to the knuckle contour, matched by the
  // cyclic shift that pairs nearest points.
  const std::vector<Vec3> b0 = bld.positions(palm0);
  int best = 0;
  double bestCost = std::numeric_limits<double>::infinity();
  for (int r = 0; r < kArmPoints; ++r) {
    double cost = 0;
    for (int i = 0; i < kArmPoints; ++i)
      cost += (b0[i] - kp[(i + r) % kArmPoints]).squaredNorm();
    if (cost < bestCost) bestCost = cost, best = r;
  }
  std::vector<Vec3> kRot(kArmPoints);
  for (int i = 0; i < kArmPoints; ++i)
    kRot[i] = kp[(i + best) % kArmPoints];
  bld.contour(hand, palm0);
  for (double t : {0.22, 0.44, 0.64, 0.82}) {
    std::vector<Vec3> ps;
    for (int i = 0; i < kArmPoints; ++i) {
      Vec3 q = lerp(b0[i], kRot[i], t);
      // The palm is fuller between wrist and knuckles than a straight blend.
      const Vec3 mid =
          lerp(armCentre(0.8663), Vec3(0.5 * (c1.x() + c4.x()), q.y(), 0.5 * (c1.z() + c4.z())), t);
      Vec3 out = q - Vec3(mid.x(), q.y(), mid.z());
      q += out * (0.10 * std::sin(kPi * t));
      ps.push_back(q);
    }
    bld.contour(hand, bld.vertices(ps));
  }
  std::vector<std::uint32_t> knuckle = bld.vertices(kRot);
  bld.contour(hand, knuckle);
  // Back in knuckle-layout order.
  std::vector<std::uint32_t> kv(kArmPoints);
  for (int i = 0; i < kArmPoints; ++i)
    kv[(i + best) % kArmPoints] = knuckle[i];
  // Web middles, a little lower than the knuckle contour.
  auto webMid = [&](const Vec3& a, const Vec3& b) {
    return bld.vertex(Vec3(0.5 * (a.x() + b.x()), yk - 0.009, 0.5 * (a.z() + b.z())));
  };
  const std::uint32_t wmIm = webMid(wpIm, wbIm), wmMr = webMid(wpMr, wbMr), wmRp = webMid(wpRp, wbRp);
  // Knuckle layout indices: 0..2 index front arc, 3 wpIm, 4 middle palm, 5 wpMr, 6 ring palm, 7 wpRp,
  // 8..12 pinky arc, 13 wbRp, 14 ring back, 15 wbMr, 16 middle back, 17 wbIm, 18..19 index back arc.
  buildFinger(bld, {"l_index1", "l_index2", "l_index3", "l_index_distal_tip", 0.0092},
              {kv[0], kv[1], kv[2], kv[3], wmIm, kv[17], kv[18], kv[19]});
  buildFinger(bld, {"l_middle1", "l_middle2", "l_middle3", "l_middle_distal_tip", 0.0096},
              {kv[3], kv[4], kv[5], wmMr, kv[15], kv[16], kv[17], wmIm});
  buildFinger(bld, {"l_ring1", "l_ring2", "l_ring3", "l_ring_distal_tip", 0.0090},
              {kv[5], kv[6], kv[7], wmRp, kv[13], kv[14], kv[15], wmMr});
  buildFinger(bld, {"l_pinky1", "l_pinky2", "l_pinky3", "l_pinky_distal_tip", 0.0080},
              {kv[7], kv[8], kv[9], kv[10], kv[11], kv[12], kv[13], wmRp});
  buildThumb(bld, thumb0);
  std::reverse(arc.begin(), arc.end());  // front to back
  return arc;
}

// ---------------------------------------------------------------------------------------------------
// Yoke (shoulders), neck and head: 72 points, symmetric. Head extents from sellion, supramenton,
// menton, gonion, tragion, nuchale and skull_tip.
constexpr int kHeadPoints = 72;

// Angle of yoke/neck/head point i of the left half (0 front .. 36 back): 5 degrees apart.
double headAngle(int i) {
  return i * 5.0 * kPi / 180.0;
}

// Neck base contour point (tilted: suprasternale in front, cervicale at the back).
Vec3 neckBasePoint(double a) {
  const double c = std::cos(a), s = std::sin(a);
  const double y = 1.4955 - 0.0245 * c + 0.012 * s * s;
  const Frame f{Vec3(0, y, -0.013), Vec3::UnitZ(), Vec3::UnitX()};
  return ringPoint(f, {0.068, 0.0685, 0.063, 0.063, 2.2}, a);
}
// Neck top contour height (under the chin in front, below the nuchale at the back).
double neckTopY(double a) {
  return 1.552 - 0.040 * std::cos(a) + 0.004 * std::sin(a) * std::sin(a);
}

const Curve kHeadWidth({1.47, 1.51, 1.535, 1.55, 1.565, 1.58, 1.595, 1.61, 1.625, 1.64, 1.655},
                       {0.058, 0.052, 0.057, 0.061, 0.064, 0.066, 0.068, 0.071, 0.073, 0.074, 0.075});
const Curve kHeadFront({1.47, 1.505, 1.515, 1.525, 1.535, 1.545, 1.56, 1.58, 1.60, 1.62, 1.64, 1.655},
                       {0.050, 0.044, 0.050, 0.066, 0.077, 0.081, 0.084, 0.087, 0.088, 0.085, 0.086, 0.090});
const Curve kHeadBack({1.50, 1.55, 1.585, 1.60, 1.62, 1.64, 1.655},
                      {0.070, 0.068, 0.076, 0.084, 0.097, 0.104, 0.106});
constexpr double kHeadEquator = 1.655;
constexpr double kHeadTop = 1.7504;

// Radial head surface: superellipse extents by height (elliptic dome above the equator) plus features.
Vec3 headPoint(double y, double a, Region* region) {
  double width, front, back, zc = 0.0;
  if (y <= kHeadEquator) {
    width = kHeadWidth(y), front = kHeadFront(y), back = kHeadBack(y);
  } else {
    const double t = (y - kHeadEquator) / (kHeadTop - kHeadEquator);
    const double f = std::sqrt(std::max(0.0, 1.0 - t * t));
    width = kHeadWidth(kHeadEquator) * f, front = kHeadFront(kHeadEquator) * f,
    back = kHeadBack(kHeadEquator) * f;
    zc = 0.012 * t * t;  // the skull tip sits a little in front of the dome's centre
  }
  const double n = y < 1.57 ? 2.0 - 0.3 * smoothstep(1.57, 1.53, y) * std::max(0.0, std::cos(a)) : 2.1;
  const Frame fr{Vec3(0, y, zc), Vec3::UnitZ(), Vec3::UnitX()};
  Vec3 p = ringPoint(fr, {front, back, width, width, n}, a);
  const double x = p.x();
  const double facing = smoothstep(0.3, 0.8, std::cos(a));  // front of the face
  double dz = 0;
  // Nose: ridge from the sellion to the tip, alae beside the tip, sharp underside.
  const Vec3 sellion = site("sellion");
  if (y > 1.586 && y < 1.64) {
    const double t = std::clamp((sellion.y() - y) / (sellion.y() - 1.598), 0.0, 1.0);
    const double under = smoothstep(1.586, 1.598, y);
    const double height = (0.003 + 0.022 * t * t * (1.6 - 0.6 * t)) * under * smoothstep(1.642, 1.628, y);
    const double halfWidth = 0.006 + 0.007 * t;
    dz += height * std::exp(-(x * x) / (halfWidth * halfWidth));
    dz += 0.007 * gauss(std::abs(x) - 0.016, 0.006, y - 1.600, 0.006);
  }
  dz += 0.005 * gauss(std::abs(x) - 0.022, 0.02, y - 1.650, 0.005);   // brow ridge
  dz -= 0.007 * gauss(std::abs(x) - 0.033, 0.012, y - 1.633, 0.009);  // eye sockets
  dz += 0.003 * gauss(std::abs(x) - 0.033, 0.007, y - 1.633, 0.005);  // eyeballs
  dz += 0.004 * gauss(std::abs(x) - 0.046, 0.012, y - 1.612, 0.010);  // cheekbones
  dz += 0.005 * gauss(x, 0.017, y - 1.579, 0.0045);                   // upper lip
  dz += 0.006 * gauss(x, 0.015, y - 1.564, 0.0045);                   // lower lip
  dz -= 0.003 * gauss(x, 0.022, y - 1.5715, 0.0022);                  // mouth line
  dz += 0.004 * gauss(x, 0.014, y - 1.545, 0.008);                    // chin
  p.z() += dz * facing;
  // Ears: stick out sideways behind the tragion.
  const Vec3 tragion = site("l_tragion");
  const double side = smoothstep(0.5, 0.85, std::abs(std::sin(a)));
  const double ear =
      0.013 * gauss(p.z() - (tragion.z() - 0.016), 0.014, y - (tragion.y() - 0.002), 0.022) * side;
  p.x() += std::copysign(ear, x);
  if (region) {
    *region = Region::kSkin;
    const double ax = std::abs(x);
    if (ear > 0.004)
      *region = Region::kEar;
    else if (facing > 0.5 && std::hypot(ax - 0.033, (y - 1.633) * 1.3) < 0.016)
      *region = Region::kEye;
    else if (facing > 0.5 && ax < 0.022 && y > 1.588 && y < 1.64)
      *region = Region::kNose;
    else if (facing > 0.5 && ax < 0.029 && y > 1.556 && y < 1.586)
      *region = Region::kMouth;
  }
  return p;
}

void buildYokeNeckHead(Builder& bld, const Torso& torso, const std::vector<std::uint32_t>& deltoidArc) {
  GenericBody& b = bld.body();
  const std::vector<std::uint32_t>& top = torso.rings.back();
  // Yoke first contour (left half): chest front arc, deltoid arc, chest back arc.
  std::vector<std::uint32_t> uHalf(top.begin(), top.begin() + 11);
  uHalf.insert(uHalf.end(), deltoidArc.begin(), deltoidArc.end());
  uHalf.insert(uHalf.end(), top.begin() + 14, top.begin() + 25);
  const std::vector<std::uint32_t> u = bld.symmetricRing(uHalf, kHeadPoints);
  const int yoke = seg("t1"), c4 = seg("c4"), c2 = seg("c2"), skull = seg("skull");
  bld.contour(yoke, u);
  // Each first-contour point rises to its neck-base point along a quadratic Bezier whose control point
  // sits above it at the neck-base height: over the shoulder this passes the acromion.
  std::vector<Vec3> base;
  for (int i = 0; i <= kHeadPoints / 2; ++i)
    base.push_back(neckBasePoint(headAngle(i)));
  auto half = [&](std::vector<Vec3> ps) {
    Builder::centreX(ps);
    return bld.symmetricRing(bld.vertices(ps), kHeadPoints);
  };
  for (double t : {0.2, 0.4, 0.6, 0.8, 1.0}) {
    std::vector<Vec3> ps;
    for (int i = 0; i <= kHeadPoints / 2; ++i) {
      const Vec3 p0 = bld.pos(uHalf[i]), p2 = base[i];
      const Vec3 p1(p0.x() * 0.97, std::max(p0.y(), p2.y()) + 0.004,
                    0.5 * (p0.z() + p2.z()) + 0.5 * (p0.z() - p2.z()) * 0.9);
      ps.push_back((1 - t) * (1 - t) * p0 + 2 * (1 - t) * t * p1 + t * t * p2);
    }
    bld.contour(yoke, half(ps));
  }
  // Neck: from the neck base to the neck top, slightly waisted.
  std::vector<Vec3> neckTop;
  for (int i = 0; i <= kHeadPoints / 2; ++i)
    neckTop.push_back(headPoint(neckTopY(headAngle(i)), headAngle(i), nullptr));
  bld.contour(c4, b.segments[yoke].contours.back());
  const std::vector<double> neckTs = {0.2, 0.4, 0.6, 0.8, 1.0};
  for (std::size_t k = 0; k < neckTs.size(); ++k) {
    const double t = neckTs[k];
    if (k == 3) bld.contour(c2, b.segments[c4].contours.back());
    std::vector<Vec3> ps;
    for (int i = 0; i <= kHeadPoints / 2; ++i) {
      Vec3 q = lerp(base[i], neckTop[i], t);
      const Vec3 axis(0, q.y(), lerp(Vec3(0, 0, -0.013), Vec3(0, 0, -0.006), t).z());
      q = axis + (q - axis) * (1.0 - 0.06 * std::sin(kPi * t));
      ps.push_back(q);
    }
    bld.contour(k >= 3 ? c2 : c4, half(ps));
  }
  // Head: contours rise from the tilted neck top to level contours by 6 cm up, then the dome.
  bld.contour(skull, b.segments[c2].contours.back());
  // Level of contour 0 at the side of the head; contours climb from there in 4 mm steps.
  const double mean = neckTopY(kPi / 2);
  std::vector<double> levels;
  for (double y = mean + 0.004; y < kHeadEquator + 1e-9; y += 0.004)
    levels.push_back(y);
  for (double t : {0.12, 0.24, 0.36, 0.47, 0.58, 0.68, 0.77, 0.85, 0.91, 0.955, 0.985}) {
    levels.push_back(kHeadEquator + t * (kHeadTop - kHeadEquator));
  }
  for (double level : levels) {
    std::vector<Vec3> ps;
    std::vector<Region> rs;
    for (int i = 0; i <= kHeadPoints / 2; ++i) {
      const double a = headAngle(i);
      // Tilt of the neck top, fading out over 6.5 cm so contours stay ordered (dy/dlevel > 0 everywhere).
      const double tilt = (neckTopY(a) - mean) * std::max(0.0, 1.0 - (level - mean) / 0.065);
      Region r;
      ps.push_back(headPoint(level + tilt, a, &r));
      rs.push_back(r);
    }
    const std::vector<std::uint32_t> ring = half(ps);
    for (int i = 0; i <= kHeadPoints / 2; ++i) {
      b.regions[ring[i]] = rs[i];
      b.regions[ring[(kHeadPoints - i) % kHeadPoints]] = rs[i];
    }
    bld.contour(skull, ring);
  }
  const Vec3 tip = site("skull_tip");
  const std::uint32_t apex = bld.cap(skull, Vec3(0, kHeadTop, std::clamp(tip.z(), -0.01, 0.02)));
  (void)apex;
}

}  // namespace

void buildGrid(GenericBody& body) {
  body.segments.assign(hanim::kJointCount, {});
  for (int i = 0; i < hanim::kJointCount; ++i)
    body.segments[i].joint = i;
  Builder bld(body);
  const Torso torso = buildTorso(bld);

  std::uint32_t v0 = static_cast<std::uint32_t>(body.skin.positions.size());
  std::size_t t0 = body.skin.triangles.size();
  buildLeftLeg(bld, torso);
  bld.mirrorLimb(v0, t0,
                 {seg("l_thigh"), seg("l_calf"), seg("l_hindfoot"), seg("l_midproximal"), seg("l_middistal"),
                  seg("l_forefoot")});

  v0 = static_cast<std::uint32_t>(body.skin.positions.size());
  t0 = body.skin.triangles.size();
  const std::vector<std::uint32_t> arc = buildLeftArm(bld, torso);
  std::vector<int> armSegments = {seg("l_upperarm"),         seg("l_forearm"),        seg("l_hand"),
                                  seg("l_thumb_metacarpal"), seg("l_thumb_proximal"), seg("l_thumb_distal")};
  for (const char* f : {"index", "middle", "ring", "pinky"})
    for (const char* part : {"proximal", "middle", "distal"})
      armSegments.push_back(seg(std::string("l_") + f + "_" + part));
  bld.mirrorLimb(v0, t0, armSegments);

  buildYokeNeckHead(bld, torso, arc);

  // Hands and feet are feature-superior regions.
  for (std::size_t v = 0; v < body.grid.size(); ++v) {
    const std::string_view name = hanim::joints()[body.grid[v].segment].segment;
    const bool foot = name.ends_with("hindfoot") || name.ends_with("midproximal") ||
                      name.ends_with("middistal") || name.ends_with("forefoot");
    const bool hand =
        name.ends_with("hand") || name.find("thumb") != std::string_view::npos ||
        name.find("index") != std::string_view::npos || name.find("middle_") != std::string_view::npos ||
        name.find("ring_") != std::string_view::npos || name.find("pinky") != std::string_view::npos;
    if (foot) body.regions[v] = Region::kFoot;
    if (hand) body.regions[v] = Region::kHand;
  }
}

}  // namespace station::body::detail
