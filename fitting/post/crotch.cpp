// The crotch onto the scan's. The range heads see the trunk's underside between the thighs only at its rim,
// and the generic body's midline there has two vertices 8-9 cm apart (front and back of the crotch):
// projection lands the back one at the rim of the scan's crotch hole, and the skin between them cannot dip to
// the visitor's crotch (the avatar's saddle stood 4-7 mm above the scan's on the MakeHuman averages, the
// inseam that much long). The scan's own saddle, found by the tape-measure definition with rays cast up
// through the scan, is where the crotch is; the skin around the avatar's saddle is moved onto it (down, or up
// where refinement left it sagging below the scan's).
#include <algorithm>
#include <cmath>

#include "fitting/hanim/hanim.h"
#include "fitting/measure/measure.h"
#include "fitting/post/post_internal.h"

namespace station::post::detail {
namespace {

constexpr double kAcross = 0.03;   // the move fades to none this far across the body from the saddle (m)
constexpr double kAlong = 0.045;   // ... this far along the body (z) ...
constexpr double kAbove = 0.03;    // ... and this far above it (m); skin below the saddle (the thighs) stays
constexpr double kBelow = 0.003;   // skin this close under the saddle still counts as the saddle's
constexpr double kMinGap = 0.001;  // saddles closer than this are the same
constexpr int kPasses = 3;

double fade(double d, double radius) {
  if (d >= radius) return 0;
  const double c = std::cos(0.5 * 3.14159265358979323846 * d / radius);
  return c * c;
}

}  // namespace

void crotchOntoScan(const body::GenericBody& generic, const refine::ScanIndex& scan,
                    const PostOptions& options, const avatar::FittedBody& fitted,
                    std::vector<Vec3>& positions, PostReport& report) {
  auto centres = avatar::captureJointCentres(fitted);
  const auto l = hanim::jointIndex("l_hip"), r = hanim::jointIndex("r_hip");
  if (!centres || !l || !r) return;
  const Vec3 mid = 0.5 * ((*centres)[*l] + (*centres)[*r]);
  const double minHeight = options.floorHeight + 0.3 * (mid.y() - options.floorHeight);
  if (!(mid.y() > minHeight)) return;
  // The scan's saddle: the lowest scan point above minHeight on a vertical line is the first hit of a ray
  // cast up from there.
  auto scanLowest = [&](double x, double z) {
    Ray ray;
    ray.origin = Vec3(x, minHeight, z).cast<float>();
    ray.direction = Eigen::Vector3f::UnitY();
    ray.tFar = static_cast<float>(mid.y() + 0.3 - minHeight);
    const Hit hit = scan.caster.closestHit(ray);
    return hit.hit() ? minHeight + hit.t : std::numeric_limits<double>::infinity();
  };
  auto target = measure::crotchSaddle(scanLowest, mid.x(), mid.z());
  if (!target) return;  // no crotch in the scan (a hole all through): the refined shape stays
  report.crotchScanHeight = target->height;
  // The skin's saddle, searched on the triangles that can hold it (under the hip joints, within 5 cm of
  // their midpoint across: the whole skin made the search 15 ms of post's 60 on a 500k-triangle scan).
  Mesh skin;
  auto cropSkin = [&] {
    skin.positions = positions;
    skin.triangles.clear();
    for (const Tri& t : generic.skin.triangles) {
      const Vec3 &a = positions[t[0]], &b = positions[t[1]], &c = positions[t[2]];
      if (std::min({a.y(), b.y(), c.y()}) > mid.y() || std::min({a.x(), b.x(), c.x()}) > mid.x() + 0.05 ||
          std::max({a.x(), b.x(), c.x()}) < mid.x() - 0.05)
        continue;
      skin.triangles.push_back(t);
    }
  };
  for (int pass = 0; pass < kPasses; ++pass) {
    cropSkin();
    auto saddle = measure::crotchSaddle(skin, mid.x(), mid.z(), minHeight);
    if (!saddle) return;
    const double gap = saddle->height - target->height;
    if (pass == 0) report.crotchAboveScanBefore = gap;
    report.crotchAboveScanAfter = gap;
    // Only by what the scan's crotch can be trusted for: a saddle found through a hole, on its far side
    // inside the body, is not the visitor's crotch (it lies centimetres up).
    const bool lower = gap >= kMinGap && gap <= options.crotchMaxLowering;
    const bool raise = gap <= -kMinGap && -gap <= options.crotchMaxRaising;
    if (!lower && !raise) return;
    for (std::size_t v = 0; v < positions.size(); ++v) {
      Vec3& p = positions[v];
      const double above = p.y() - saddle->height;
      if (above < -kBelow || above >= kAbove) continue;
      const double w = fade(std::abs(p.x() - saddle->x), kAcross) *
                       fade(std::abs(p.z() - saddle->z), kAlong) * fade(std::max(0.0, above), kAbove);
      if (w <= 0) continue;
      p.y() -= w * gap;
      if (pass == 0) ++report.crotchVerticesMoved;
    }
  }
  cropSkin();
  if (auto saddle = measure::crotchSaddle(skin, mid.x(), mid.z(), minHeight))
    report.crotchAboveScanAfter = saddle->height - target->height;
}

}  // namespace station::post::detail
