// Posture, rough per-part scaling and the fine contour fit of photo-cloning.
#include "fitting/photo/shape_fit.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "fitting/avatar/avatar.h"
#include "fitting/hanim/hanim.h"

namespace station::photo {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Joint indices of the LOA-2 skeleton (fitting/hanim order).
constexpr int kLShoulder = 25, kLElbow = 26, kLWrist = 27, kRShoulder = 49, kRElbow = 50, kRWrist = 51;
constexpr int kLHip = 2, kLKnee = 3, kLAnkle = 4, kRHip = 8, kRAnkle = 10;
// Joints 0..22: the root, pelvis, legs, feet and spine up to the skull (the arms and hands come after).
constexpr int kLastTrunkOrLegJoint = 22;

enum class Part { kTorso, kHead, kLLeg, kRLeg, kLArm, kRArm, kLHand, kRHand, kLFoot, kRFoot };

Part partOf(int joint) {
  if (joint > kLAnkle && joint <= 7) return Part::kLFoot;
  if (joint > kRAnkle && joint <= 13) return Part::kRFoot;
  if (joint >= kLHip && joint <= kLAnkle) return Part::kLLeg;
  if (joint >= kRHip && joint <= kRAnkle) return Part::kRLeg;
  if (joint >= 20 && joint <= 22) return Part::kHead;
  if (joint >= 27 && joint <= 46) return Part::kLHand;
  if (joint >= 51 && joint <= 70) return Part::kRHand;
  if (joint >= 25 && joint <= 26) return Part::kLArm;
  if (joint >= 49 && joint <= 50) return Part::kRArm;
  return Part::kTorso;
}

// A monotone piecewise-linear map through knots (x sorted), extrapolated with the end slopes.
struct Piecewise {
  std::vector<double> x, y;
  void add(double a, double b) {
    if (!std::isfinite(a) || !std::isfinite(b)) return;
    if (!x.empty() && (a <= x.back() + 1e-3 || b <= y.back() + 1e-3)) return;
    x.push_back(a);
    y.push_back(b);
  }
  double operator()(double v) const {
    if (x.size() < 2) return x.empty() ? v : v + (y[0] - x[0]);
    std::size_t i = 1;
    while (i + 1 < x.size() && v > x[i])
      ++i;
    const double t = (v - x[i - 1]) / (x[i] - x[i - 1]);
    return y[i - 1] + t * (y[i] - y[i - 1]);
  }
};

// Piecewise-linear in y with constant ends (used for width ratios).
struct Profile {
  std::vector<double> x, r;
  void add(double a, double b) {
    if (!std::isfinite(a) || !std::isfinite(b)) return;
    if (!x.empty() && a <= x.back() + 1e-3) return;
    x.push_back(a);
    r.push_back(b);
  }
  double operator()(double v) const {
    if (x.empty()) return 1.0;
    if (v <= x.front()) return r.front();
    if (v >= x.back()) return r.back();
    std::size_t i = 1;
    while (v > x[i])
      ++i;
    const double t = (v - x[i - 1]) / (x[i] - x[i - 1]);
    return r[i - 1] + t * (r[i] - r[i - 1]);
  }
};

const Eigen::Vector2d* pt(const std::vector<PlaneFeature>& f, const char* name) {
  const PlaneFeature* p = findFeature(f, name);
  return p ? &p->hy : nullptr;
}

double yOf(const std::vector<PlaneFeature>& f, const char* a, const char* b = nullptr) {
  const Eigen::Vector2d* p = pt(f, a);
  const Eigen::Vector2d* q = b ? pt(f, b) : nullptr;
  if (p && q) return 0.5 * (p->y() + q->y());
  if (p) return p->y();
  return kNaN;
}

double spacing(const std::vector<PlaneFeature>& f, const char* a, const char* b) {
  const Eigen::Vector2d* p = pt(f, a);
  const Eigen::Vector2d* q = pt(f, b);
  return p && q ? std::abs(p->x() - q->x()) : kNaN;
}

double ratio(double p, double g, double lo = 0.7, double hi = 1.4) {
  if (!std::isfinite(p) || !std::isfinite(g) || g < 1e-3) return kNaN;
  return std::clamp(p / g, lo, hi);
}

double angleFrom(const Eigen::Vector2d* a, const Eigen::Vector2d* b, int side) {
  if (!a || !b) return kNaN;
  return std::atan2(side * (b->x() - a->x()), a->y() - b->y()) / kDeg;
}

// Depth reference of the side features present in both sets.
double sideCentre(const std::vector<PlaneFeature>& f, const std::vector<PlaneFeature>& other) {
  double sum = 0;
  int n = 0;
  // The rear extremes only: hands held forward join the chest and belly in the side view.
  for (const char* name : {"back", "buttock"}) {
    if (pt(f, name) && pt(other, name)) {
      sum += pt(f, name)->x();
      ++n;
    }
  }
  return n ? sum / n : kNaN;
}

}  // namespace

animation::Pose poseFromPosture(const Posture& q) {
  animation::Pose pose;
  pose.rotations.assign(71, Eigen::Quaterniond::Identity());
  auto rot = [](double deg, const Eigen::Vector3d& axis) {
    return Eigen::Quaterniond(Eigen::AngleAxisd(deg * kDeg, axis));
  };
  // Forward swing first (about x, in the side plane), then the abduction about z, which keeps the arm's
  // depth: an upper arm the swing brought into the front plane stays there when raised.
  pose.rotations[kLShoulder] = rot(q.lShoulderAbductionDeg, Eigen::Vector3d::UnitZ()) *
                               rot(-q.lShoulderFlexionDeg, Eigen::Vector3d::UnitX());
  pose.rotations[kRShoulder] = rot(-q.rShoulderAbductionDeg, Eigen::Vector3d::UnitZ()) *
                               rot(-q.rShoulderFlexionDeg, Eigen::Vector3d::UnitX());
  pose.rotations[kLElbow] =
      rot(q.lElbowOutwardDeg, Eigen::Vector3d::UnitZ()) * rot(-q.lElbowFlexionDeg, Eigen::Vector3d::UnitX());
  pose.rotations[kRElbow] =
      rot(-q.rElbowOutwardDeg, Eigen::Vector3d::UnitZ()) * rot(-q.rElbowFlexionDeg, Eigen::Vector3d::UnitX());
  pose.rotations[kLHip] = rot(q.lHipAbductionDeg, Eigen::Vector3d::UnitZ());
  pose.rotations[kRHip] = rot(-q.rHipAbductionDeg, Eigen::Vector3d::UnitZ());
  return pose;
}

LimbAngles limbAngles(const std::vector<PlaneFeature>& f) {
  LimbAngles a;
  a.lArm = angleFrom(pt(f, "l_arm_edge_top"), pt(f, "l_arm_edge_bottom"), 1);
  a.rArm = angleFrom(pt(f, "r_arm_edge_top"), pt(f, "r_arm_edge_bottom"), -1);
  a.lArmAxis = angleFrom(pt(f, "l_arm_axis_top"), pt(f, "l_arm_axis_bottom"), 1);
  a.rArmAxis = angleFrom(pt(f, "r_arm_axis_top"), pt(f, "r_arm_axis_bottom"), -1);
  a.lLeg = angleFrom(pt(f, "l_thigh"), pt(f, "l_ankle"), 1);
  a.rLeg = angleFrom(pt(f, "r_thigh"), pt(f, "r_ankle"), -1);
  a.lBend = angleFrom(pt(f, "l_forearm_edge_top"), pt(f, "l_forearm_edge_bottom"), 1) - a.lArm;
  a.rBend = angleFrom(pt(f, "r_forearm_edge_top"), pt(f, "r_forearm_edge_bottom"), -1) - a.rArm;
  a.lBendValid = std::isfinite(a.lBend);
  a.rBendValid = std::isfinite(a.rBend);
  a.lArmValid = std::isfinite(a.lArm);
  a.rArmValid = std::isfinite(a.rArm);
  a.lLegValid = std::isfinite(a.lLeg);
  a.rLegValid = std::isfinite(a.rLeg);
  return a;
}

avatar::FittedBody roughFit(const body::GenericBody& generic, const Posture& posture,
                            const std::vector<PlaneFeature>& gF, const std::vector<PlaneFeature>& gS,
                            const std::vector<PlaneFeature>& pF, const std::vector<PlaneFeature>& pS) {
  avatar::FittedBody fitted = avatar::genericFitted(generic);
  fitted.pose = poseFromPosture(posture);
  // Horizontal placement: the crotch in the front view, the torso depth centre in the side view.
  double dx = 0, dz = 0;
  if (pt(pF, "crotch") && pt(gF, "crotch")) dx = pt(pF, "crotch")->x() - pt(gF, "crotch")->x();
  const double zp = sideCentre(pS, gS), zg = sideCentre(gS, pS);
  if (std::isfinite(zp) && std::isfinite(zg)) dz = zp - zg;
  // Heights: floor, crotch, armpits, acromia, neck, top of head.
  Piecewise f;
  f.add(0.0, 0.0);
  for (auto [a, b] : {std::pair<const char*, const char*>{"crotch", nullptr},
                      {"l_armpit", "r_armpit"},
                      {"l_acromion", "r_acromion"},
                      {"neck_l", "neck_r"}}) {
    f.add(yOf(gF, a, b), yOf(pF, a, b));
  }
  // The top of the head from the side view: the crown lies near its plane (x = 0), while in the front view
  // its depth (which differs between bodies) shifts it through the perspective.
  if (pt(pS, "top_of_head") && pt(gS, "top_of_head"))
    f.add(yOf(gS, "top_of_head"), yOf(pS, "top_of_head"));
  else
    f.add(yOf(gF, "top_of_head"), yOf(pF, "top_of_head"));
  // Width ratios of the torso by height.
  Profile rx;
  for (auto [a, b] : {std::pair<const char*, const char*>{"hip_l", "hip_r"},
                      {"waist_l", "waist_r"},
                      {"l_armpit", "r_armpit"},
                      {"l_acromion", "r_acromion"},
                      {"neck_l", "neck_r"}}) {
    const double r = ratio(spacing(pF, a, b), spacing(gF, a, b));
    if (std::isfinite(r)) rx.add(yOf(gF, a, b), r);
  }
  auto armScale = [&](const char* a, const char* w) {
    const Eigen::Vector2d *pa = pt(pF, a), *pw = pt(pF, w), *ga = pt(gF, a), *gw = pt(gF, w);
    if (!pa || !pw || !ga || !gw) return 1.0;
    const double r = ratio((*pa - *pw).norm(), (*ga - *gw).norm(), 0.75, 1.35);
    return std::isfinite(r) ? r : 1.0;
  };
  // The arm's scale from the acromion to the wrist band's centroid (the samples within a cell of the
  // narrowest, weighted): the narrowest single sample jumps between rows centimetres apart (whole-cell
  // widths, ties), and with it the arm's length (male_heavy_short's arm length moved -36..+38 mm with the
  // visitor turned by a degree either way).
  auto wristOf = [&](const char* centroid, const char* sample) {
    return pt(pF, centroid) && pt(gF, centroid) ? centroid : sample;
  };
  const double sArm[2] = {armScale("l_acromion", wristOf("l_wrist_centroid", "l_wrist")),
                          armScale("r_acromion", wristOf("r_wrist_centroid", "r_wrist"))};
  // The hands: the front view's wrist-to-fingertip distance over the posed generic's, as far as that
  // distance shows the hand. A visitor's bent elbow points the hand forward, and the front view then sees
  // it foreshortened: the ratio is only as good as the posture's elbow (a hand 47 degrees out of the front
  // plane that the posture puts at 60 reads 0.68 / 0.50 = 1.37). Those hands (male_heavy_short's, 1.3-1.5
  // times the visitor's) were too long for the refinement's hand-length fit (within +-30 %), and with the
  // visitor turned by a degree its hand posture settled on the wrong hand (hand skin p95 90-116 mm off the
  // truth). So the ratio counts by how much of the posed generic hand lies in the front plane: fully from
  // 90 % (25 degrees out of it), not at all below 60 % (53 degrees), where the hand follows its arm's scale
  // (the refinement measures it on the scan).
  std::vector<Vec3> posedJoints;
  if (auto c = avatar::captureJointCentres(fitted)) posedJoints = std::move(*c);
  auto handScale = [&](const char* w, const char* t, int wristJoint, int tipJoint, double arm) {
    const Eigen::Vector2d *pw = pt(pF, w), *pt2 = pt(pF, t), *gw = pt(gF, w), *gt = pt(gF, t);
    if (!pw || !pt2 || !gw || !gt || posedJoints.empty()) return 1.0;
    const double r = ratio((*pw - *pt2).norm() / arm, (*gw - *gt).norm(), 0.6, 1.4);
    if (!std::isfinite(r)) return 1.0;
    const Vec3 hand = (posedJoints[tipJoint] - posedJoints[wristJoint]).normalized();
    const double inPlane = std::sqrt(std::max(0.0, 1.0 - hand.z() * hand.z()));
    const double trust = std::clamp((inPlane - 0.6) / 0.3, 0.0, 1.0);
    return 1.0 + trust * (r - 1.0);
  };
  const double sHand[2] = {
      handScale("l_wrist", "l_fingertip", kLWrist, *hanim::jointIndex("l_middle3"), sArm[0]),
      handScale("r_wrist", "r_fingertip", kRWrist, *hanim::jointIndex("r_middle3"), sArm[1])};
  const std::vector<Vec3>& J = generic.jointCentres;
  const Vec3 shoulder[2] = {J[kLShoulder], J[kRShoulder]};
  const Vec3 wrist[2] = {J[kLWrist], J[kRWrist]};
  const double rAc = std::isfinite(rx(J[kLShoulder].y())) ? rx(J[kLShoulder].y()) : 1.0;
  Vec3 shoulderNew[2];
  for (int s = 0; s < 2; ++s)
    shoulderNew[s] = Vec3(shoulder[s].x() * rAc, f(shoulder[s].y()), shoulder[s].z());
  const Vec3 hip[2] = {J[kLHip], J[kRHip]};
  double hipShift[2];
  for (int s = 0; s < 2; ++s)
    hipShift[s] = hip[s].x() * (rx(hip[s].y()) - 1.0);
  // Feet: heel and toe tip of the side view set the foot length and where it sits along z.
  double footScale = 1.0, footHeel = kNaN, genericHeel = kNaN;
  if (pt(pS, "heel") && pt(pS, "toe_tip") && pt(gS, "heel") && pt(gS, "toe_tip")) {
    const double r = ratio(pt(pS, "toe_tip")->x() - pt(pS, "heel")->x(),
                           pt(gS, "toe_tip")->x() - pt(gS, "heel")->x(), 0.75, 1.3);
    if (std::isfinite(r)) {
      footScale = r;
      footHeel = pt(pS, "heel")->x() - dz;
      genericHeel = pt(gS, "heel")->x();
    }
  }
  auto foot = [&](const Vec3& v, double shift) {
    const double z = std::isfinite(footHeel) ? footHeel + footScale * (v.z() - genericHeel) : v.z();
    return Vec3(v.x() + shift, f(v.y()), z);
  };
  // Shins: the generic's leans back 10 cm from knee to ankle, the visitor's stands as the foot's place says.
  // The lower leg is sheared along z from nothing at the knee to the foot's shift at the ankle, so it meets
  // the foot: translated with the leg instead, the shin met the moved foot with a step at the instep and the
  // ankle centre ended behind the heel.
  const double kneeY = J[kLKnee].y(), ankleY = J[kLAnkle].y();
  const double ankleShift = foot(J[kLAnkle], 0).z() - J[kLAnkle].z();
  auto shin = [&](const Vec3& v, double shift) {
    const double t = std::clamp((kneeY - v.y()) / (kneeY - ankleY), 0.0, 1.0);
    return Vec3(v.x() + shift, f(v.y()), v.z() + t * ankleShift);
  };
  auto apply = [&](Part part, const Vec3& v) -> Vec3 {
    switch (part) {
      case Part::kTorso:
        return Vec3(v.x() * rx(v.y()), f(v.y()), v.z());
      case Part::kHead:
        return Vec3(v.x(), f(v.y()), v.z());
      case Part::kLLeg:
        return shin(v, hipShift[0]);
      case Part::kRLeg:
        return shin(v, hipShift[1]);
      case Part::kLArm:
        return shoulderNew[0] + sArm[0] * (v - shoulder[0]);
      case Part::kRArm:
        return shoulderNew[1] + sArm[1] * (v - shoulder[1]);
      case Part::kLFoot:
        return foot(v, hipShift[0]);
      case Part::kRFoot:
        return foot(v, hipShift[1]);
      case Part::kLHand:
        return shoulderNew[0] + sArm[0] * (wrist[0] - shoulder[0]) + sArm[0] * sHand[0] * (v - wrist[0]);
      case Part::kRHand:
        return shoulderNew[1] + sArm[1] * (wrist[1] - shoulder[1]) + sArm[1] * sHand[1] * (v - wrist[1]);
    }
    return v;
  };
  for (std::size_t j = 0; j < J.size(); ++j)
    fitted.restJointCentres[j] = apply(partOf(static_cast<int>(j)), J[j]);
  for (std::size_t i = 0; i < generic.skin.positions.size(); ++i) {
    const body::SkinWeights& w = generic.weights[i];
    const Vec3& v = generic.skin.positions[i];
    Vec3 sum = Vec3::Zero();
    double total = 0;
    for (int k = 0; k < body::kMaxInfluences; ++k) {
      if (w.joints[k] < 0 || w.weights[k] <= 0) continue;
      sum += w.weights[k] * apply(partOf(w.joints[k]), v);
      total += w.weights[k];
    }
    fitted.restPositions[i] = total > 0 ? Vec3(sum / total) : v;
  }
  fitted.pose.rootTranslation = Vec3(dx, 0, dz);
  // The floor is y = 0 in both (the H-Anim frame), so the root keeps its height: the sole features carry the
  // perspective of the feet in front of the plane and are not used for it.
  for (auto& p : fitted.provenance)
    p = avatar::Provenance::kPhoto;
  return fitted;
}

namespace {

// Distance (metres at the contour centre) from the centre's pixel to the silhouette edge along `e`, or NaN
// when the march reaches `capPx` first (another body part continues the silhouette).
double marchToEdge(const ImageGray8& mask, const Eigen::Vector2d& pc, const Eigen::Vector2d& e, double capPx,
                   double pxPerMetre) {
  for (double t = 0.5; t <= capPx; t += 0.5) {
    const Eigen::Vector2d q = pc + t * e;
    const int u = static_cast<int>(std::floor(q.x())), v = static_cast<int>(std::floor(q.y()));
    if (!mask.contains(u, v) || !mask.at(u, v)) return (t - 0.25) / pxPerMetre;
  }
  return kNaN;
}

// For a contour centre `pc` outside the mask: the move (metres along e) that puts the contour's extent
// [tmin, tmax] (metres from the centre) onto the middle of the mask's run across it nearest the centre, found
// within that extent; NaN when the extent meets no mask pixel.
double shiftOntoRun(const ImageGray8& mask, const Eigen::Vector2d& pc, const Eigen::Vector2d& e, double tmin,
                    double tmax, double pxPerMetre) {
  auto inside = [&](double t) {
    const Eigen::Vector2d q = pc + t * pxPerMetre * e;
    const int u = static_cast<int>(std::floor(q.x())), v = static_cast<int>(std::floor(q.y()));
    return mask.contains(u, v) && mask.at(u, v) != 0;
  };
  const double step = 0.5 / pxPerMetre;
  double hit = kNaN;
  for (double t = step; t <= std::max(tmax, -tmin) && !std::isfinite(hit); t += step) {
    if (t <= tmax && inside(t))
      hit = t;
    else if (-t >= tmin && inside(-t))
      hit = -t;
  }
  if (!std::isfinite(hit)) return kNaN;
  // The run from the hit away from the centre, at most the contour's width long.
  const double dir = hit > 0 ? 1.0 : -1.0, width = tmax - tmin;
  double far = hit;
  while (std::abs(far - hit) < width && inside(far + dir * step))
    far += dir * step;
  const double runMid = 0.5 * (hit + far), contourMid = 0.5 * (tmin + tmax);
  return runMid - contourMid;
}

// Unset (NaN) scales of fitted contours (non-zero width direction) interpolated along the stack from the
// nearest set ones on either side, or the nearest one when only one side has any.
void fillAlongStack(std::vector<double>& scales, const std::vector<Vec3>& wdir) {
  const int K = static_cast<int>(scales.size());
  std::vector<double> filled = scales;
  for (int k = 0; k < K; ++k) {
    if (std::isfinite(scales[k]) || wdir[k].isZero()) continue;
    int a = k - 1, b = k + 1;
    while (a >= 0 && !std::isfinite(scales[a]))
      --a;
    while (b < K && !std::isfinite(scales[b]))
      ++b;
    if (a >= 0 && b < K)
      filled[k] = scales[a] + (scales[b] - scales[a]) * (k - a) / double(b - a);
    else if (a >= 0)
      filled[k] = scales[a];
    else if (b < K)
      filled[k] = scales[b];
  }
  scales = std::move(filled);
}

}  // namespace

Status placeLimbJoints(const body::GenericBody& generic, avatar::FittedBody& fitted,
                       std::span<const Vec3> capture) {
  // Knees: the centre of the joint's proximal ring (the boundary contour it shares with the thigh); then the
  // rest shape is recomputed. Only the knee moves: its descendants keep their places in the skin (moved
  // along, the ankle left the foot, behind the heel by 1-3 cm). (Tried on shoulders, elbows, wrists and
  // ankles too: there the generic ring centre is a worse estimate than the scaled generic centre.)
  static const int kJoints[] = {3, 9};
  for (int round = 0; round < 2; ++round) {
    // Hips: at the middle of the body's depth at the hip's height, on the hip's side of the body (the femoral
    // head lies midway between the front of the groin and the buttock; the generic joint sits in front of
    // that, and the rough fit only moves it with the body). Trunk and leg skin only (no hands there).
    for (int j : {kLHip, kRHip}) {
      const Vec3 hip = fitted.restJointCentres[j];
      double zLo = std::numeric_limits<double>::infinity(), zHi = -zLo;
      // The skin's cross-section at the hip's height: where triangle edges cross the plane y = hip.y.
      for (std::size_t t = 0; t < generic.skin.triangles.size(); ++t) {
        const int segment = generic.triangleSegment[t];
        if (segment < 0 || segment > kLastTrunkOrLegJoint) continue;
        const Tri& tri = generic.skin.triangles[t];
        for (int e = 0; e < 3; ++e) {
          const Vec3& a = fitted.restPositions[tri[e]];
          const Vec3& b = fitted.restPositions[tri[(e + 1) % 3]];
          const double da = a.y() - hip.y(), db = b.y() - hip.y();
          if ((da < 0) == (db < 0)) continue;
          const Vec3 p = a + (da / (da - db)) * (b - a);
          if (p.x() * hip.x() <= 0) continue;
          zLo = std::min(zLo, p.z());
          zHi = std::max(zHi, p.z());
        }
      }
      if (zHi > zLo) fitted.restJointCentres[j].z() = 0.5 * (zLo + zHi);
    }
    for (int j : kJoints) {
      const auto& contours = generic.segments[j].contours;
      if (contours.empty()) continue;
      Vec3 c = Vec3::Zero();
      for (std::uint32_t v : contours.front())
        c += fitted.restPositions[v];
      c /= static_cast<double>(contours.front().size());
      fitted.restJointCentres[j] = c;
    }
    STATION_ASSIGN_OR_RETURN(fitted.restPositions, avatar::restFromCapture(generic, fitted, capture));
  }
  return ok();
}

void fitContours(const body::GenericBody& generic, std::span<const int> segments, const FitView& front,
                 const FitView& left, const FitView& right, const PhotoOptions& options,
                 std::vector<Vec3>& P) {
  const std::size_t n = P.size();
  const double lo = 1.0 / options.maxContourScale, hi = options.maxContourScale;
  for (int pass = 0; pass < std::max(1, options.fineIterations); ++pass) {
    std::vector<Vec3> acc(n, Vec3::Zero());
    std::vector<int> cnt(n, 0);
    // The occluding parts' projections in each view, once per pass (P changes only after the pass).
    auto occluderPixels = [&](const FitView& view) {
      std::vector<Eigen::Vector2d> px;
      if (view.camera == nullptr || view.occluders == nullptr || view.occluders->size() != n) return px;
      for (std::size_t v = 0; v < n; ++v)
        if ((*view.occluders)[v])
          if (auto q = view.camera->project(P[v])) px.push_back(*q);
      return px;
    };
    const std::vector<Eigen::Vector2d> occluderPxFront = occluderPixels(front),
                                       occluderPxLeft = occluderPixels(left),
                                       occluderPxRight = occluderPixels(right);
    for (int seg : segments) {
      const auto& contours = generic.segments[seg].contours;
      const int K = static_cast<int>(contours.size());
      if (K == 0) continue;
      std::vector<Vec3> centre(K, Vec3::Zero());
      for (int k = 0; k < K; ++k) {
        for (std::uint32_t v : contours[k])
          centre[k] += P[v];
        centre[k] /= static_cast<double>(contours[k].size());
      }
      const bool leftSide = centre[K / 2].x() >= 0;
      const FitView* side = leftSide ? (left.camera ? &left : &right) : (right.camera ? &right : &left);
      std::vector<Vec3> disp(generic.segments[seg].vertices.size(), Vec3::Zero());
      std::vector<Vec3> segDisp;  // per contour point, accumulated over views
      std::vector<std::vector<Vec3>> delta(K);
      for (int k = 0; k < K; ++k)
        delta[k].assign(contours[k].size(), Vec3::Zero());
      for (const FitView* view : {&front, side}) {
        if (!view->camera || !view->mask) continue;
        const CameraModel& cam = *view->camera;
        std::vector<double> sp(K, kNaN), sm(K, kNaN), shift(K, kNaN);
        std::vector<Vec3> wdir(K, Vec3::Zero());
        const std::vector<Eigen::Vector2d>& occluderPx =
            view == &front ? occluderPxFront : (view == &left ? occluderPxLeft : occluderPxRight);
        bool anyOccluded = false;
        for (int k = 0; k < K; ++k) {
          if (centre[k].y() > view->maxContourHeight) continue;
          const Vec3 a = (centre[std::min(K - 1, k + 1)] - centre[std::max(0, k - 1)]);
          if (a.norm() < 1e-6) continue;
          const Vec3 d = (centre[k] - cam.centreWorld()).normalized();
          Vec3 w = a.normalized().cross(d);
          if (w.norm() < 0.3) continue;
          w.normalize();
          wdir[k] = w;
          auto pc = cam.project(centre[k]);
          auto pw = cam.project(centre[k] + 0.01 * w);
          if (!pc || !pw) continue;
          const double pxPerM = (*pw - *pc).norm() / 0.01;
          if (pxPerM < 1e-6) continue;
          const Eigen::Vector2d e = (*pw - *pc) / (*pw - *pc).norm();
          double tmax = -1e9, tmin = 1e9;
          Eigen::Vector2d qPlus = *pc, qMinus = *pc;  // the pixels of the extreme vertices on either side
          for (std::uint32_t vi : contours[k]) {
            auto q = cam.project(P[vi]);
            if (!q) continue;
            const double t = (*q - *pc).dot(e) / pxPerM;
            if (t > tmax) qPlus = *q;
            if (t < tmin) qMinus = *q;
            tmax = std::max(tmax, t);
            tmin = std::min(tmin, t);
          }
          if (tmax < 1e-3 || tmin > -1e-3) continue;
          const int u = static_cast<int>(std::floor(pc->x())), v = static_cast<int>(std::floor(pc->y()));
          if (!view->mask->contains(u, v) || !view->mask->at(u, v)) {
            // The centre lies outside the silhouette (the rough fit put the limb beside the photo's): the
            // contour is moved along w onto the nearest silhouette run across it within its own extent, and
            // the next pass fits its sides.
            shift[k] = shiftOntoRun(*view->mask, *pc, e, tmin, tmax, pxPerM);
            continue;
          }
          const double occ = view->occlusionFactor > 0 ? view->occlusionFactor : options.occlusionFactor;
          // A side whose edge an occluding part may make at this height is left to the neighbours: the part
          // projects (within 1.5 cm across the limb) between 70 % of the contour's extent and 2 cm beyond
          // it, so it overlaps or touches that edge (a part seen apart, behind a gap, does not matter: the
          // march stops in the gap).
          const Eigen::Vector2d across(-e.y(), e.x());
          auto lineStart = [&](const Eigen::Vector2d& q) {
            const Eigen::Vector2d s = *pc + (q - *pc).dot(across) * across;
            const int su = static_cast<int>(std::floor(s.x())), sv = static_cast<int>(std::floor(s.y()));
            return view->mask->contains(su, sv) && view->mask->at(su, sv) ? s : *pc;
          };
          bool hidePlus = false, hideMinus = false;
          for (const Eigen::Vector2d& q : occluderPx) {
            if (std::abs((q - *pc).dot(across)) > 0.015 * pxPerM) continue;
            const double t = (q - *pc).dot(e) / pxPerM;
            hidePlus = hidePlus || (t > 0.7 * tmax && t < tmax + 0.02);
            hideMinus = hideMinus || (t < 0.7 * tmin && t > tmin - 0.02);
          }
          // Each side is measured along the line through its extreme vertex (parallel to e): a contour that
          // is not perpendicular to the view's image plane (the upper torso's and the neck's rings slope
          // front to back by several cm) reaches its extent there, not at the centre's height. The line
          // starts across from the centre (inside the silhouette; else the centre's line is used).
          // A contour that an occluding part may hide keeps the centre's line for both sides (the lines of
          // occluded, filled waist contours pushed female_slim_tall's belly 3-5 cm out).
          const bool occluded = hidePlus || hideMinus;
          const Eigen::Vector2d startPlus = occluded ? *pc : lineStart(qPlus);
          const Eigen::Vector2d startMinus = occluded ? *pc : lineStart(qMinus);
          const double mp =
              hidePlus ? kNaN : marchToEdge(*view->mask, startPlus, e, occ * tmax * pxPerM, pxPerM);
          const double mm =
              hideMinus ? kNaN : marchToEdge(*view->mask, startMinus, -e, occ * -tmin * pxPerM, pxPerM);
          double a1 = std::isfinite(mp) ? mp / tmax : kNaN;
          double a2 = std::isfinite(mm) ? mm / -tmin : kNaN;
          if (view->upperSideOnly) {
            if (std::abs(w.y()) < std::sqrt(0.5)) continue;
            (w.y() > 0 ? a2 : a1) = 1.0;
            if (!std::isfinite(a1) || !std::isfinite(a2)) continue;
            a1 = std::min(a1, 1.0);
            a2 = std::min(a2, 1.0);
          }
          const bool shrinkOnly = centre[k].y() > view->shrinkOnlyAbove;
          const double top = shrinkOnly ? 1.0 : hi;
          // Shrink-only contours narrow by at most 5 % per pass: deeper cuts folded the top of the torso
          // (vt1) against the shoulders, which are not fitted (0.95: front IoU +0.0024 over the photo bench,
          // 444 turned rest triangles against 475 without the narrowing; unlimited: +0.0047 but 688).
          const double bottom = shrinkOnly ? std::max(lo, 0.95) : lo;
          if (hidePlus || hideMinus) {
            anyOccluded = true;
            sp[k] = std::isfinite(a1) ? std::clamp(a1, bottom, top) : kNaN;
            sm[k] = std::isfinite(a2) ? std::clamp(a2, bottom, top) : kNaN;
            continue;
          }
          if (!std::isfinite(a1) && !std::isfinite(a2)) continue;
          if (!std::isfinite(a1)) a1 = a2;
          if (!std::isfinite(a2)) a2 = a1;
          sp[k] = std::clamp(a1, bottom, top);
          sm[k] = std::clamp(a2, bottom, top);
        }
        // Occluded sides: interpolated along the stack from the nearest fitted contours on either side
        // (the nearest one when only one side has any); the other side of the same contour when none.
        if (anyOccluded) {
          fillAlongStack(sp, wdir);
          fillAlongStack(sm, wdir);
          for (int k = 0; k < K; ++k) {
            if (!std::isfinite(sp[k])) sp[k] = sm[k];
            if (!std::isfinite(sm[k])) sm[k] = sp[k];
          }
        }
        // Neighbours stay smooth: [1 2 1] over valid contours.
        std::vector<double> sp2 = sp, sm2 = sm;
        for (int k = 0; k < K; ++k) {
          if (!std::isfinite(sp[k])) continue;
          double wsum = 2, a = 2 * sp[k], b = 2 * sm[k];
          for (int j : {k - 1, k + 1}) {
            if (j < 0 || j >= K || !std::isfinite(sp[j])) continue;
            a += sp[j];
            b += sm[j];
            wsum += 1;
          }
          sp2[k] = a / wsum;
          sm2[k] = b / wsum;
        }
        for (int k = 0; k < K; ++k) {
          if (std::isfinite(shift[k])) {
            for (std::size_t i = 0; i < contours[k].size(); ++i)
              delta[k][i] += wdir[k] * shift[k];
            continue;
          }
          if (!std::isfinite(sp2[k])) continue;
          const Vec3& w = wdir[k];
          for (std::size_t i = 0; i < contours[k].size(); ++i) {
            const double t = (P[contours[k][i]] - centre[k]).dot(w);
            const double s = t > 0 ? sp2[k] : sm2[k];
            delta[k][i] += w * (t * (s - 1.0));
          }
        }
      }
      // A vertex on several contours of this segment (none expected) or several segments is averaged.
      for (int k = 0; k < K; ++k) {
        for (std::size_t i = 0; i < contours[k].size(); ++i) {
          acc[contours[k][i]] += delta[k][i];
          cnt[contours[k][i]] += 1;
        }
      }
    }
    for (std::size_t i = 0; i < n; ++i)
      if (cnt[i] > 0) P[i] += acc[i] / cnt[i];
  }
}

}  // namespace station::photo
