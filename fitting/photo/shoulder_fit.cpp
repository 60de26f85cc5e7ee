#include "fitting/photo/shoulder_fit.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "core/log.h"

namespace station::photo {
namespace {

constexpr double kColumn = 0.005;    // column width along x (m)
constexpr double kMaxMove = 0.04;    // farthest edge searched from the skin's top (m)
constexpr double kDepth = 0.07;      // the move fades to none this far below the top (m)
constexpr double kNeckFade = 0.015;  // fade-in past the neck's side (m)
constexpr double kArmFade = 0.02;    // fade-out past the acromion (m)
constexpr double kPi = 3.14159265358979323846;
constexpr double kMaxTurnCos = 0.5;  // a triangle's normal may turn by at most 60 degrees

bool inside(const ImageGray8& mask, const Eigen::Vector2d& q) {
  const int u = static_cast<int>(std::floor(q.x())), v = static_cast<int>(std::floor(q.y()));
  return mask.contains(u, v) && mask.at(u, v) != 0;
}

// Signed distance (m) from the pixel q along the image direction e to the silhouette's edge: > 0 when q is
// inside (the edge lies ahead), < 0 when outside (the edge lies behind); NaN when none within maxPx.
double edgeAlong(const ImageGray8& mask, const Eigen::Vector2d& q, const Eigen::Vector2d& e, double maxPx,
                 double pxPerMetre) {
  const bool in = inside(mask, q);
  for (double t = 0.5; t <= maxPx; t += 0.5) {
    if (in && !inside(mask, q + t * e)) return (t - 0.25) / pxPerMetre;
    if (!in && inside(mask, q - t * e)) return -(t - 0.25) / pxPerMetre;
  }
  return std::numeric_limits<double>::quiet_NaN();
}

// Linear interpolation of the finite entries of `values` (columns) at fractional column c; NaN when none.
double atColumn(const std::vector<double>& values, double c) {
  const int n = static_cast<int>(values.size());
  if (n == 0) return std::numeric_limits<double>::quiet_NaN();
  const int i = std::clamp(static_cast<int>(std::floor(c)), 0, n - 1), j = std::min(n - 1, i + 1);
  const double f = std::clamp(c - i, 0.0, 1.0);
  if (std::isfinite(values[i]) && std::isfinite(values[j])) return (1 - f) * values[i] + f * values[j];
  return std::isfinite(values[i]) ? values[i] : values[j];
}

double smoothStep(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

}  // namespace

ShoulderFitReport fitShoulderTops(const FitView& front, std::span<const Tri> triangles,
                                  const std::vector<std::uint8_t>& movable,
                                  const std::array<double, 2>& neckX, const std::array<double, 2>& ceiling,
                                  const std::array<double, 2>& acromionX, std::vector<Vec3>& P) {
  ShoulderFitReport report;
  std::array<double, 2> start = neckX;
  if (!front.camera || !front.mask || movable.size() != P.size()) return report;
  const CameraModel& cam = *front.camera;
  for (int side = 0; side < 2; ++side) {
    const double s = side == 0 ? 1.0 : -1.0;
    const double x0 = neckX[side], x1 = acromionX[side];
    if (!(std::isfinite(x0) && std::isfinite(x1) && x1 > x0 + 0.03)) continue;
    const int columns = static_cast<int>(std::floor((x1 - x0) / kColumn)) + 1;
    auto columnOf = [&](double x) { return (s * x - x0) / kColumn; };
    for (int pass = 0; pass < 2; ++pass) {
      // Each column's highest skin point in the image (on the skin's section by the plane x = column, under
      // the neck feature's height: the neck and head stand above), and the edge's distance from it.
      std::vector<double> move(columns, std::numeric_limits<double>::quiet_NaN()), top = move;
      std::vector<double> best(columns, -std::numeric_limits<double>::infinity());
      std::vector<Vec3> topPoint(columns, Vec3::Zero());
      for (const Tri& t : triangles) {
        if (!movable[t[0]] || !movable[t[1]] || !movable[t[2]]) continue;
        double lo = std::numeric_limits<double>::infinity(), hi = -lo;
        for (int i = 0; i < 3; ++i) {
          lo = std::min(lo, s * P[t[i]].x());
          hi = std::max(hi, s * P[t[i]].x());
        }
        const int k0 = std::max(0, static_cast<int>(std::ceil((lo - x0) / kColumn)));
        const int k1 = std::min(columns - 1, static_cast<int>(std::floor((hi - x0) / kColumn)));
        for (int k = k0; k <= k1; ++k) {
          const double xc = s * (x0 + k * kColumn);
          for (int i = 0; i < 3; ++i) {
            const Vec3& a = P[t[i]];
            const Vec3& b = P[t[(i + 1) % 3]];
            if ((a.x() - xc) * (b.x() - xc) > 0 || a.x() == b.x()) continue;
            const Vec3 p = a + ((xc - a.x()) / (b.x() - a.x())) * (b - a);
            if (p.y() > ceiling[side]) continue;
            const auto q = cam.project(p);
            if (q && -q->y() > best[k]) {  // image rows grow downward
              best[k] = -q->y();
              topPoint[k] = p;
            }
          }
        }
      }
      // The shoulder starts where its top, coming out from the neck, falls less steeply than 45 degrees.
      int first = -1;
      for (int k = 1; k < columns && first < 0; ++k)
        if (std::isfinite(best[k]) && std::isfinite(best[k - 1]) && topPoint[k].y() < ceiling[side] - 0.01 &&
            topPoint[k - 1].y() - topPoint[k].y() < kColumn)
          first = k;
      if (first < 0) break;
      if (pass == 0) start[side] = x0 + first * kColumn;
      for (int k = first; k < columns; ++k) {
        if (!std::isfinite(best[k])) continue;
        const Vec3& p = topPoint[k];
        const auto q = cam.project(p), up = cam.project(p + Vec3(0, 0.01, 0));
        if (!q || !up || (*up - *q).norm() < 1e-9) continue;
        const double pxPerM = (*up - *q).norm() / 0.01;
        const Eigen::Vector2d e = (*up - *q).normalized();
        move[k] = edgeAlong(*front.mask, *q, e, kMaxMove * pxPerM, pxPerM);
        top[k] = p.y();
      }
      // Smoothed along the shoulder ([1 2 1] twice over the columns that have a move).
      for (int round = 0; round < 2; ++round) {
        std::vector<double> smoothed = move;
        for (int k = 0; k < columns; ++k) {
          if (!std::isfinite(move[k])) continue;
          double sum = 2 * move[k], weight = 2;
          for (int j : {k - 1, k + 1})
            if (j >= 0 && j < columns && std::isfinite(move[j])) {
              sum += move[j];
              weight += 1;
            }
          smoothed[k] = sum / weight;
        }
        move = smoothed;
      }
      int fitted = 0;
      for (double m : move)
        fitted += std::isfinite(m);
      if (logger("photo")->should_log(spdlog::level::debug)) {
        std::string list;
        for (int k = 0; k < columns; ++k)
          if (std::isfinite(move[k]))
            list += fmt::format(" {:.3f}:{:+.1f}", s * (x0 + k * kColumn), 1000 * move[k]);
        logger("photo")->debug("shoulder top {} pass {}: x m: move mm{}", side == 0 ? "left" : "right", pass,
                               list);
      }
      if (pass == 0) report.columns[side] = fitted;
      if (fitted < 3) break;
      std::vector<double> dy(P.size(), 0.0);
      for (std::size_t v = 0; v < P.size(); ++v) {
        if (!movable[v]) continue;
        const double along = s * P[v].x();
        if (along < start[side] || along > x1 + kArmFade) continue;
        const double c = std::min(columnOf(P[v].x()), static_cast<double>(columns - 1));
        const double m = atColumn(move, c), t = atColumn(top, c);
        if (!std::isfinite(m) || !std::isfinite(t)) continue;
        const double fade =
            smoothStep((along - start[side]) / kNeckFade) * (1 - smoothStep((along - x1) / kArmFade));
        const double below = std::max(0.0, t - P[v].y());
        if (below >= kDepth) continue;
        dy[v] = fade * 0.5 * (1 + std::cos(kPi * below / kDepth)) * m;
      }
      // No triangle may turn over, nor by more than 60 degrees (the skin there may already lean against the
      // generic body's): the moves of a triangle that would are halved (at most six times, then dropped) for
      // its corners.
      const std::vector<Vec3> before = P;
      auto normalOf = [](const std::vector<Vec3>& X, const Tri& t) {
        return (X[t[1]] - X[t[0]]).cross(X[t[2]] - X[t[0]]);
      };
      for (int round = 0; round <= 6; ++round) {
        for (std::size_t v = 0; v < P.size(); ++v)
          P[v].y() = before[v].y() + dy[v];
        std::vector<char> halve(P.size(), 0);
        bool any = false;
        for (const Tri& t : triangles) {
          if (dy[t[0]] == 0 && dy[t[1]] == 0 && dy[t[2]] == 0) continue;
          const Vec3 a = normalOf(before, t), b = normalOf(P, t);
          if (a.dot(b) > kMaxTurnCos * a.norm() * b.norm()) continue;
          any = true;
          for (int k = 0; k < 3; ++k)
            halve[t[k]] = 1;
        }
        if (!any) break;
        for (std::size_t v = 0; v < P.size(); ++v)
          if (halve[v]) dy[v] = round < 6 ? 0.5 * dy[v] : 0.0;
        if (round == 6)
          for (std::size_t v = 0; v < P.size(); ++v)
            P[v].y() = before[v].y() + dy[v];
      }
      for (std::size_t v = 0; v < P.size(); ++v)
        report.maxMove[side] = std::max(report.maxMove[side], std::abs(dy[v]));
    }
  }
  return report;
}

}  // namespace station::photo
