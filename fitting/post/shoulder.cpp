// Shoulder rebuilt with Hermite splines (paper §2.3.2): mid-shoulder (neck base), end-shoulder (the arm's
// boundary contour) and the point two contours down the upper arm are the control points. Only skin the scan
// did not set moves onto it.
#include <algorithm>
#include <cmath>

#include "fitting/hanim/hanim.h"
#include "fitting/post/post_internal.h"

namespace station::post::detail {
namespace {

Vec3 hermite(const Vec3& p0, const Vec3& t0, const Vec3& p1, const Vec3& t1, double u) {
  const double u2 = u * u, u3 = u2 * u;
  return (2 * u3 - 3 * u2 + 1) * p0 + (u3 - 2 * u2 + u) * t0 + (-2 * u3 + 3 * u2) * p1 + (u3 - u2) * t1;
}

void oneShoulder(const body::GenericBody& generic, int armSegment, const PostOptions& options,
                 const std::vector<avatar::Provenance>& provenance, std::vector<Vec3>& positions,
                 PostReport& report) {
  const body::SkinSegment& yoke = generic.segments[*hanim::segmentIndex("t1")];
  const body::SkinSegment& arm = generic.segments[armSegment];
  if (yoke.contours.size() < 3 || arm.contours.size() < 3) return;
  const std::size_t width = yoke.contours[0].size();
  for (const auto& c : yoke.contours)
    if (c.size() != width) return;  // columns need one point count through the yoke
  const std::vector<std::uint32_t>& armFirst = arm.contours[0];
  // Columns of the yoke whose bottom point lies on the arm's boundary contour (the deltoid arc).
  struct Column {
    std::size_t k;    // index in the yoke contours
    std::size_t arm;  // index in the arm contours
  };
  std::vector<Column> columns;
  double top = -1e9;
  for (std::size_t k = 0; k < width; ++k) {
    const auto it = std::find(armFirst.begin(), armFirst.end(), yoke.contours[0][k]);
    if (it == armFirst.end()) continue;
    columns.push_back({k, static_cast<std::size_t>(it - armFirst.begin())});
    top = std::max(top, positions[yoke.contours[0][k]].y());
  }
  const std::size_t last = yoke.contours.size() - 1;
  for (const Column& col : columns) {
    const Vec3 p1 = positions[yoke.contours[0][col.k]];
    if (p1.y() < top - 0.03) continue;  // only the top of the shoulder, not the front/back of the arm pit
    const Vec3 p0 = positions[yoke.contours[last][col.k]];
    if (arm.contours[2].size() != armFirst.size()) continue;
    const Vec3 p2 = positions[arm.contours[2][col.arm]];
    const double chord = (p1 - p0).norm();
    if (chord < 1e-6 || (p2 - p1).norm() < 1e-9) continue;
    // Tangents: along the column where it leaves the neck, and along the upper arm into end-shoulder.
    const Vec3 down = positions[yoke.contours[last - 1][col.k]] - p0;
    if (down.norm() < 1e-9) continue;
    const Vec3 t0 = down.normalized() * chord;
    const Vec3 t1 = (p2 - p1).normalized() * chord;
    std::vector<Vec3> curve(65);
    for (std::size_t i = 0; i < curve.size(); ++i)
      curve[i] = hermite(p0, t0, p1, t1, static_cast<double>(i) / (curve.size() - 1));
    for (std::size_t c = 1; c < last; ++c) {
      // Skin projection landed on the scan is the visitor's: the spline only stands in where it did not.
      const std::uint32_t v = yoke.contours[c][col.k];
      if (v < provenance.size() && provenance[v] == avatar::Provenance::kScan) continue;
      Vec3& p = positions[v];
      // Closest point of the sampled curve (projection onto its polyline).
      Vec3 best = curve[0];
      double bestD = 1e9;
      for (std::size_t i = 0; i + 1 < curve.size(); ++i) {
        const Vec3 e = curve[i + 1] - curve[i];
        const double t = std::clamp((p - curve[i]).dot(e) / std::max(1e-18, e.squaredNorm()), 0.0, 1.0);
        const Vec3 q = curve[i] + t * e;
        if ((p - q).norm() < bestD) {
          bestD = (p - q).norm();
          best = q;
        }
      }
      if (bestD <= options.shoulderTolerance) continue;
      p = best;
      ++report.shoulderVerticesMoved;
      report.shoulderMaxMove = std::max(report.shoulderMaxMove, bestD);
    }
  }
}

}  // namespace

void shoulderSpline(const body::GenericBody& generic, const PostOptions& options,
                    const std::vector<avatar::Provenance>& provenance, std::vector<Vec3>& positions,
                    PostReport& report) {
  oneShoulder(generic, *hanim::segmentIndex("l_upperarm"), options, provenance, positions, report);
  oneShoulder(generic, *hanim::segmentIndex("r_upperarm"), options, provenance, positions, report);
}

}  // namespace station::post::detail
