// The torso row at the scan's bust level (see stages.h, placeBustRow).
#include <algorithm>
#include <cmath>
#include <limits>
#include <string_view>

#include "fitting/hanim/hanim.h"
#include "fitting/refine/stages.h"

namespace station::refine {
namespace {

constexpr double kBin = 0.005;            // height bins of the scan's front profile (m)
constexpr double kLevelFrom = 0.10;       // the bust lies between these fractions of the way from the
constexpr double kLevelTo = 0.45;         // shoulder joints down to the hip joints (as fitting/measure's)
constexpr double kTorsoHalfWidth = 0.75;  // of half the shoulder joints' distance: the torso's front, no arm
constexpr double kMaxShare = 0.45;        // a row moves at most this share of the way to its neighbour row
constexpr double kMinMove = 0.001;        // smaller level differences leave the rows as they are (m)

// The rows (contours) of the 48-point torso rings from the waist to the chest, bottom to top, each once (a
// segment's first contour is the one below's last). Empty when the generic body has another layout.
std::vector<const std::vector<std::uint32_t>*> torsoRows(const body::GenericBody& generic) {
  std::vector<const std::vector<std::uint32_t>*> rows;
  for (std::string_view name : {"l1", "t10", "t6"}) {
    const std::optional<int> s = hanim::segmentIndex(name);
    if (!s || *s >= static_cast<int>(generic.segments.size())) return {};
    const body::SkinSegment& seg = generic.segments[*s];
    for (std::size_t c = 0; c < seg.contours.size(); ++c) {
      if (!rows.empty() && c == 0 && seg.contours[c] == *rows.back()) continue;
      if (!rows.empty() && seg.contours[c].size() != rows.front()->size()) return {};
      rows.push_back(&seg.contours[c]);
    }
  }
  return rows;
}

double meanHeight(const std::vector<Vec3>& p, const std::vector<std::uint32_t>& row) {
  double sum = 0;
  for (std::uint32_t v : row)
    sum += p[v].y();
  return row.empty() ? 0.0 : sum / static_cast<double>(row.size());
}

}  // namespace

double scanBustLevel(const ScanIndex& scan, const Vec3& leftShoulder, const Vec3& rightShoulder,
                     const Vec3& midHip, double minConfidence) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (scan.mesh == nullptr) return nan;
  const Vec3 midSh = 0.5 * (leftShoulder + rightShoulder);
  const double torso = midSh.y() - midHip.y();
  const double halfWidth = kTorsoHalfWidth * 0.5 * std::abs(leftShoulder.x() - rightShoulder.x());
  if (!(torso > 0) || !(halfWidth > 0)) return nan;
  const double y0 = midSh.y() - kLevelTo * torso, y1 = midSh.y() - kLevelFrom * torso;
  const int bins = static_cast<int>(std::floor((y1 - y0) / kBin)) + 1;
  std::vector<double> front(bins, -std::numeric_limits<double>::infinity());
  const std::vector<Vec3>& p = scan.mesh->positions;
  for (std::size_t v = 0; v < p.size(); ++v) {
    if (p[v].y() < y0 || p[v].y() >= y0 + bins * kBin || std::abs(p[v].x() - midSh.x()) > halfWidth) continue;
    if (!scan.confidence.empty() && scan.confidence[v] < minConfidence) continue;
    const int b = static_cast<int>((p[v].y() - y0) / kBin);
    front[b] = std::max(front[b], p[v].z());
  }
  // The most prominent level, to a fraction of a bin by the parabola through it and its neighbours.
  const int b = static_cast<int>(std::max_element(front.begin(), front.end()) - front.begin());
  if (!std::isfinite(front[b])) return nan;
  double offset = 0;
  if (b > 0 && b + 1 < bins && std::isfinite(front[b - 1]) && std::isfinite(front[b + 1])) {
    const double curvature = front[b - 1] - 2 * front[b] + front[b + 1];
    if (curvature < 0) offset = std::clamp(0.5 * (front[b - 1] - front[b + 1]) / curvature, -0.5, 0.5);
  }
  return y0 + (b + 0.5 + offset) * kBin;
}

Result<BustRowResult> placeBustRow(const body::GenericBody& generic, const ScanIndex& scan,
                                   const RefineOptions& options, avatar::FittedBody& fitted) {
  BustRowResult out;
  const auto rows = torsoRows(generic);
  if (rows.size() < 3) return out;
  STATION_ASSIGN_OR_RETURN(const std::vector<Vec3> joints, avatar::captureJointCentres(fitted));
  auto joint = [&](const char* name) { return joints[*hanim::jointIndex(name)]; };
  out.level = scanBustLevel(scan, joint("l_shoulder"), joint("r_shoulder"),
                            0.5 * (joint("l_hip") + joint("r_hip")), options.minConfidence);
  if (!std::isfinite(out.level)) return out;
  STATION_ASSIGN_OR_RETURN(std::vector<Vec3> capture, avatar::capturePositions(generic, fitted));
  std::vector<double> height(rows.size());
  for (std::size_t r = 0; r < rows.size(); ++r)
    height[r] = meanHeight(capture, *rows[r]);
  // The nearest row with a row above and below it (the lowest and the highest stay: they hold the waist's
  // and the yoke's shape).
  std::size_t best = 0;
  for (std::size_t r = 1; r + 1 < rows.size(); ++r)
    if (best == 0 || std::abs(height[r] - out.level) < std::abs(height[best] - out.level)) best = r;
  const double move = out.level - height[best];
  if (std::abs(move) < kMinMove) return out;
  const std::size_t toward = move > 0 ? best + 1 : best - 1;
  const double gap = height[toward] - height[best];
  if (std::abs(gap) < 1e-6 || (gap > 0) != (move > 0)) return out;
  const double share = std::min(kMaxShare, move / gap);
  // Each vertex slides along its column's edge towards the neighbour row: it stays on the skin's surface.
  const std::vector<std::uint32_t>& row = *rows[best];
  const std::vector<std::uint32_t>& next = *rows[toward];
  for (std::size_t k = 0; k < row.size(); ++k)
    capture[row[k]] += share * (capture[next[k]] - capture[row[k]]);
  STATION_ASSIGN_OR_RETURN(fitted.restPositions, avatar::restFromCapture(generic, fitted, capture));
  out.row = static_cast<int>(best);
  out.moved = share * gap;
  return out;
}

}  // namespace station::refine
