// Hand lengths: each hand stretched or shortened along its own axis so its fingertips reach as far as the
// scan's.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <string>

#include "core/log.h"
#include "core/raycast/ray_caster.h"
#include "fitting/hanim/hanim.h"
#include "fitting/refine/stages.h"

namespace station::refine {
namespace {

constexpr double kTipPercentile = 0.995;      // the tip: this share of the part's points lies behind it
constexpr double kMaxOwnerDistance = 0.03;    // a scan point counts for the part within this of its skin (m)
constexpr std::size_t kMinScanPoints = 150;   // fewer scan points of the part: its length is left alone
constexpr int kRounds = 2;                    // measure, scale, measure again
constexpr std::size_t kMaxCandidates = 4000;  // scan points near a hand looked at, at most

// The parts' roots. (The feet were tried too: their toes reached the scan's, truth -> avatar improved by
// 0.3 mm per area, but avatar -> truth on the feet worsened by 0.3-2.2 mm p95; left out.)
constexpr const char* kParts[] = {"l_wrist", "r_wrist"};

// The direction from `root` to the mean of `points`; zero when undefined.
template <class Points>
Vec3 meanDirection(const Points& points, const Vec3& root) {
  Vec3 sum = Vec3::Zero();
  for (const auto& p : points)
    sum += p.template cast<double>() - root;
  return sum.norm() > 1e-9 ? Vec3(sum.normalized()) : Vec3::Zero();
}

double percentile(std::vector<double> values, double q) {
  const std::size_t k = std::min(values.size() - 1, static_cast<std::size_t>(q * values.size()));
  std::nth_element(values.begin(), values.begin() + k, values.end());
  return values[k];
}

}  // namespace

Result<LengthFitResult> fitHandLengths(const body::GenericBody& generic, const ScanIndex& scan,
                                       const RefineOptions& options, avatar::FittedBody& fitted) {
  LengthFitResult result;
  const std::size_t n = generic.skin.positions.size();
  std::vector<int> partOf(hanim::kJointCount, -1);  // joint -> the kParts entry whose subtree holds it
  std::vector<std::vector<float>> weight;           // per part: per vertex summed weight on its subtree
  for (std::size_t p = 0; p < std::size(kParts); ++p) {
    const int root = *hanim::jointIndex(kParts[p]);
    std::vector<std::uint8_t> subtree(hanim::kJointCount, 0);
    for (int j = 0; j < hanim::kJointCount; ++j)
      if (hanim::isAncestorOrSelf(root, j)) {
        partOf[j] = static_cast<int>(p);
        subtree[j] = 1;
      }
    weight.push_back(weightOnJoints(generic, subtree));
    result.parts.push_back({kParts[p], 1.0, 0, 0.0, 0.0});
  }
  const Mesh& s = *scan.mesh;
  std::vector<std::uint8_t> onSurface(s.positions.size(), 0);  // scan vertices some triangle uses
  for (const Tri& t : s.triangles)
    for (int k = 0; k < 3; ++k)
      onSurface[t[k]] = 1;
  for (int round = 0; round < kRounds; ++round) {
    STATION_ASSIGN_OR_RETURN(const Mesh skin, avatar::captureMesh(generic, fitted));
    STATION_ASSIGN_OR_RETURN(const RayCaster skinCaster, RayCaster::build(skin));
    STATION_ASSIGN_OR_RETURN(const std::vector<Eigen::Isometry3d> world, avatar::captureJointWorld(fitted));
    for (std::size_t p = 0; p < std::size(kParts); ++p) {
      const int root = *hanim::jointIndex(kParts[p]);
      const Vec3 c = world[root].translation();
      // The avatar's tip along its axis (towards the mean of the skin that mostly belongs to the part):
      // its farthest such vertex.
      std::vector<Vec3> own;
      for (std::size_t v = 0; v < n; ++v)
        if (weight[p][v] >= 0.5) own.push_back(skin.positions[v]);
      const Vec3 axis = meanDirection(own, c);
      if (axis.isZero()) continue;
      double avatarTip = 0;
      for (const Vec3& q : own)
        avatarTip = std::max(avatarTip, (q - c).dot(axis));
      if (avatarTip < 0.05) continue;
      // The scan's: scan points ahead of the root within reach, whose closest skin is this part's.
      std::vector<Vec3f> candidates;
      for (std::size_t i = 0; i < s.positions.size(); ++i) {
        if (!onSurface[i]) continue;
        if (!scan.confidence.empty() && scan.confidence[i] < options.minConfidence) continue;
        const Vec3 d = s.positions[i] - c;
        const double t = d.dot(axis);
        if (t < 0.2 * avatarTip || t > (1.0 + 2 * options.handLengthMaxChange) * avatarTip) continue;
        if ((d - t * axis).norm() > 0.8 * avatarTip) continue;
        candidates.push_back(s.positions[i].cast<float>());
      }
      // A dense scan holds tens of thousands of points on a hand: a few thousand measure its tip.
      if (candidates.size() > kMaxCandidates) {
        const std::size_t stride = (candidates.size() + kMaxCandidates - 1) / kMaxCandidates;
        std::vector<Vec3f> fewer;
        for (std::size_t i = 0; i < candidates.size(); i += stride)
          fewer.push_back(candidates[i]);
        candidates.swap(fewer);
      }
      std::vector<ClosestPoint> owner(candidates.size());
      skinCaster.closestPoints(candidates, static_cast<float>(kMaxOwnerDistance), owner);
      std::vector<Vec3f> mine;
      for (std::size_t i = 0; i < candidates.size(); ++i) {
        if (!owner[i].found()) continue;
        const int segment = generic.triangleSegment[owner[i].triangle];
        if (segment >= 0 && partOf[segment] == static_cast<int>(p)) mine.push_back(candidates[i]);
      }
      // The scan's tip along its own axis (a hand posed a little off the scan's still measures its length).
      const Vec3 scanAxis = meanDirection(mine, c);
      std::vector<double> along;
      for (const Vec3f& q : mine)
        along.push_back((q.cast<double>() - c).dot(scanAxis));
      LengthFitResult::Part& out = result.parts[p];
      out.scanPoints = along.size();
      if (along.size() < kMinScanPoints) continue;
      const double scanTip = percentile(along, kTipPercentile);
      out.avatarTipM = avatarTip;
      out.scanTipM = scanTip;
      const double total = out.scale * scanTip / avatarTip;
      const double ratio = scanTip / avatarTip;
      logger("refine")->debug("length {}: tip {:.1f} mm, scan {:.1f} mm ({} points), scale {:.3f}", kParts[p],
                              1e3 * avatarTip, 1e3 * scanTip, along.size(), ratio);
      // A stretch beyond the bounds is a hole (the scan's fingers missing: only the wrist's skin is left)
      // or a part of the scan that is not this hand: the length is left as it is.
      if (std::abs(total - 1.0) > options.handLengthMaxChange) continue;
      if (std::abs(ratio - 1.0) < 1e-3) continue;
      out.scale = total;
      // Stretch the rest shape along the part's rest axis ahead of its root (the default pose has every
      // joint unrotated, so the capture axis turned back by the root's world rotation): skin by its weight
      // on the part (the wrist or ankle crease blends), joints below the root fully.
      const Vec3 restAxis = world[root].linear().transpose() * axis;
      const Vec3 rc = fitted.restJointCentres[root];
      for (std::size_t v = 0; v < n; ++v) {
        if (weight[p][v] <= 0) continue;
        const double t = (fitted.restPositions[v] - rc).dot(restAxis);
        if (t > 0) fitted.restPositions[v] += weight[p][v] * (ratio - 1.0) * t * restAxis;
      }
      for (int j = 0; j < hanim::kJointCount; ++j) {
        if (partOf[j] != static_cast<int>(p) || j == root) continue;
        const double t = (fitted.restJointCentres[j] - rc).dot(restAxis);
        if (t > 0) fitted.restJointCentres[j] += (ratio - 1.0) * t * restAxis;
      }
    }
  }
  return result;
}

}  // namespace station::refine
