// The elbow ring onto the arm's bend (see post_internal.h, elbowRingsOntoBend and slideElbowRing).
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "fitting/hanim/hanim.h"
#include "fitting/measure/arm.h"
#include "fitting/post/post_internal.h"

namespace station::post::detail {
namespace {

constexpr double kMinMove = 0.005;  // nearer bends leave the arm as it is (m)
constexpr double kMaxMove = 0.08;   // farther ones are not trusted (m)
constexpr double kEndMargin =
    0.02;  // the bend must lie this far inside the armpit's and the wrist's rings (m)

// One arm's rings from the shoulder to the wrist, each once, and the elbow ring's index; empty when the arm
// has another layout.
struct ArmChain {
  std::vector<const std::vector<std::uint32_t>*> rings;
  std::size_t elbow = 0;
  std::vector<double> along;  // each ring centre's distance along the chain of centres (m)
  std::vector<Vec3> centre;
};

ArmChain armChain(const body::GenericBody& generic, const std::string& side, const std::vector<Vec3>& p) {
  ArmChain chain;
  const auto upper = hanim::segmentIndex(side + "_upperarm"), fore = hanim::segmentIndex(side + "_forearm");
  if (!upper || !fore) return {};
  for (int seg : {*upper, *fore})
    for (const auto& c : generic.segments[seg].contours) {
      if (!chain.rings.empty() && c == *chain.rings.back()) continue;
      if (!chain.rings.empty() && c.size() != chain.rings.front()->size()) return {};
      chain.rings.push_back(&c);
    }
  chain.elbow = generic.segments[*upper].contours.size() - 1;
  if (chain.rings.size() < chain.elbow + 3) return {};
  chain.centre.assign(chain.rings.size(), Vec3::Zero());
  chain.along.assign(chain.rings.size(), 0.0);
  for (std::size_t i = 0; i < chain.rings.size(); ++i) {
    for (std::uint32_t v : *chain.rings[i])
      chain.centre[i] += p[v];
    chain.centre[i] /= static_cast<double>(chain.rings[i]->size());
    if (i > 0) chain.along[i] = chain.along[i - 1] + (chain.centre[i] - chain.centre[i - 1]).norm();
  }
  return chain;
}

}  // namespace

bool slideElbowRing(const body::GenericBody& generic, const std::string& side, double delta,
                    std::vector<Vec3>& positions) {
  const ArmChain chain = armChain(generic, side, positions);
  if (chain.rings.empty()) return false;
  const std::vector<double>& s = chain.along;
  const std::size_t first = 1, last = chain.rings.size() - 1, e = chain.elbow;  // first and last stay
  const double target = s[e] + delta;
  if (!(target > s[first] + kEndMargin && target < s[last] - kEndMargin)) return false;
  auto remap = [&](double x) {
    if (x <= s[e]) return s[first] + (x - s[first]) * (target - s[first]) / (s[e] - s[first]);
    return target + (x - s[e]) * (s[last] - target) / (s[last] - s[e]);
  };
  const std::vector<Vec3> before = positions;
  for (std::size_t i = first + 1; i < last; ++i) {
    const double x = remap(s[i]);
    std::size_t j = first;
    while (j + 1 < last && s[j + 1] < x)
      ++j;
    const double t = std::clamp((x - s[j]) / std::max(1e-12, s[j + 1] - s[j]), 0.0, 1.0);
    const std::vector<std::uint32_t>&ring = *chain.rings[i], &a = *chain.rings[j], &b = *chain.rings[j + 1];
    for (std::size_t k = 0; k < ring.size(); ++k)
      positions[ring[k]] = before[a[k]] + t * (before[b[k]] - before[a[k]]);
  }
  return true;
}

Status elbowRingsOntoBend(const body::GenericBody& generic, avatar::FittedBody& fitted, PostReport& report) {
  STATION_ASSIGN_OR_RETURN(std::vector<Vec3> capture, avatar::capturePositions(generic, fitted));
  STATION_ASSIGN_OR_RETURN(const std::vector<Vec3> joints, avatar::captureJointCentres(fitted));
  Mesh mesh;
  mesh.positions = capture;
  mesh.triangles = generic.skin.triangles;
  bool moved = false;
  for (const std::string side : {"l", "r"}) {
    const auto sh = hanim::jointIndex(side + "_shoulder"), el = hanim::jointIndex(side + "_elbow"),
               wr = hanim::jointIndex(side + "_wrist"),
               other = hanim::jointIndex(side == "l" ? "r_shoulder" : "l_shoulder");
    const ArmChain chain = armChain(generic, side, mesh.positions);
    if (!sh || !el || !wr || !other || chain.rings.empty()) continue;
    // The bend: the arm's elbow landmark (the upper arm's and forearm's axes' closest approach), the search
    // aimed at the elbow joint, then twice at the landmark found.
    const double lateral = joints[*sh].x() >= joints[*other].x() ? 1.0 : -1.0;
    Vec3 bend = joints[*el];
    bool found = false;
    for (int aim = 0; aim < 3; ++aim) {
      auto landmarks =
          measure::detail::armLandmarks(mesh, joints[*sh], bend, joints[*wr], lateral, side.c_str());
      if (!landmarks) break;
      found = true;
      bend = landmarks->elbow;
    }
    // Its place along the chain: the closest point of the ring centres' polyline.
    double target = chain.along[chain.elbow], nearest = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; found && i + 1 < chain.rings.size(); ++i) {
      const Vec3 d = chain.centre[i + 1] - chain.centre[i];
      const double t =
          std::clamp((bend - chain.centre[i]).dot(d) / std::max(1e-12, d.squaredNorm()), 0.0, 1.0);
      const double dist = (chain.centre[i] + t * d - bend).norm();
      if (dist < nearest) {
        nearest = dist;
        target = chain.along[i] + t * (chain.along[i + 1] - chain.along[i]);
      }
    }
    const double delta = target - chain.along[chain.elbow];
    const bool slide = found && std::abs(delta) >= kMinMove && std::abs(delta) <= kMaxMove &&
                       slideElbowRing(generic, side, delta, capture);
    report.elbowMoves.emplace_back(side + "_elbow", slide ? delta : 0.0);
    moved = moved || slide;
  }
  if (!moved) return {};
  STATION_ASSIGN_OR_RETURN(fitted.restPositions, avatar::restFromCapture(generic, fitted, capture));
  return {};
}

}  // namespace station::post::detail
