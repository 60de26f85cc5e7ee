// The torso ring at the scan's bust level (see stages.h, placeBustRow).
#include <algorithm>
#include <cmath>
#include <limits>

#include "fitting/body/torso_rings.h"
#include "fitting/hanim/hanim.h"
#include "fitting/refine/stages.h"

namespace station::refine {
namespace {

constexpr double kBin = 0.005;            // height bins of the scan's front profile (m)
constexpr double kLevelFrom = 0.10;       // the bust lies between these fractions of the way from the
constexpr double kLevelTo = 0.45;         // shoulder joints down to the hip joints (as fitting/measure's)
constexpr double kTorsoHalfWidth = 0.75;  // of half the shoulder joints' distance: the torso's front, no arm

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
  STATION_ASSIGN_OR_RETURN(const std::vector<Vec3> joints, avatar::captureJointCentres(fitted));
  auto joint = [&](const char* name) { return joints[*hanim::jointIndex(name)]; };
  out.level = scanBustLevel(scan, joint("l_shoulder"), joint("r_shoulder"),
                            0.5 * (joint("l_hip") + joint("r_hip")), options.minConfidence);
  if (!std::isfinite(out.level)) return out;
  STATION_ASSIGN_OR_RETURN(std::vector<Vec3> capture, avatar::capturePositions(generic, fitted));
  const body::RingSlide slide = body::slideRingToHeight(generic, out.level, capture);
  if (slide.ring < 0) return out;
  STATION_ASSIGN_OR_RETURN(fitted.restPositions, avatar::restFromCapture(generic, fitted, capture));
  out.row = slide.ring;
  out.moved = slide.moved;
  return out;
}

}  // namespace station::refine
