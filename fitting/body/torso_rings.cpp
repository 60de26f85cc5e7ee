#include "fitting/body/torso_rings.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string_view>

#include "fitting/hanim/hanim.h"

namespace station::body {
namespace {

constexpr double kMaxShare = 0.45;  // a ring moves at most this share of the way to its neighbour ring
constexpr double kMinMove = 0.001;  // nearer rings stay where they are (m)

double meanHeight(const std::vector<Vec3>& p, const std::vector<std::uint32_t>& ring) {
  double sum = 0;
  for (std::uint32_t v : ring)
    sum += p[v].y();
  return ring.empty() ? 0.0 : sum / static_cast<double>(ring.size());
}

}  // namespace

std::vector<const std::vector<std::uint32_t>*> torsoRings(const GenericBody& body) {
  std::vector<const std::vector<std::uint32_t>*> rings;
  for (std::string_view name : {"l1", "t10", "t6"}) {
    const std::optional<int> s = hanim::segmentIndex(name);
    if (!s || *s >= static_cast<int>(body.segments.size())) return {};
    const SkinSegment& seg = body.segments[*s];
    for (std::size_t c = 0; c < seg.contours.size(); ++c) {
      if (!rings.empty() && c == 0 && seg.contours[c] == *rings.back()) continue;
      if (!rings.empty() && seg.contours[c].size() != rings.front()->size()) return {};
      rings.push_back(&seg.contours[c]);
    }
  }
  return rings;
}

RingSlide slideRingToHeight(const GenericBody& body, double height, std::vector<Vec3>& positions) {
  RingSlide out;
  const auto rings = torsoRings(body);
  if (rings.size() < 3 || !std::isfinite(height)) return out;
  for (const auto* ring : rings)
    for (std::uint32_t v : *ring)
      if (v >= positions.size()) return out;
  std::vector<double> level(rings.size());
  for (std::size_t r = 0; r < rings.size(); ++r)
    level[r] = meanHeight(positions, *rings[r]);
  std::size_t best = 1;
  for (std::size_t r = 2; r + 1 < rings.size(); ++r)
    if (std::abs(level[r] - height) < std::abs(level[best] - height)) best = r;
  const double move = height - level[best];
  if (std::abs(move) < kMinMove) return out;
  const std::size_t toward = move > 0 ? best + 1 : best - 1;
  const double gap = level[toward] - level[best];
  if (std::abs(gap) < 1e-6 || (gap > 0) != (move > 0)) return out;
  const double share = std::min(kMaxShare, move / gap);
  const std::vector<std::uint32_t>& ring = *rings[best];
  const std::vector<std::uint32_t>& next = *rings[toward];
  for (std::size_t k = 0; k < ring.size(); ++k)
    positions[ring[k]] += share * (positions[next[k]] - positions[ring[k]]);
  out.ring = static_cast<int>(best);
  out.moved = share * gap;
  return out;
}

}  // namespace station::body
