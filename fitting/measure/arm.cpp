#include "fitting/measure/arm.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "fitting/measure/section.h"

namespace station::measure::detail {
namespace {

constexpr double kLimbRadius = 0.1;  // a limb's section lies within this of its axis point
constexpr int kAxisSections = 7;

double distanceToSegment(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / std::max(1e-12, ab.squaredNorm()), 0.0, 1.0);
  return (p - (a + t * ab)).norm();
}

// The line through the points (least squares), oriented along `along`.
Axis fitLine(const std::vector<Vec3>& points, const Vec3& along) {
  Vec3 mean = Vec3::Zero();
  for (const Vec3& p : points)
    mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const Vec3& p : points)
    scatter += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(scatter);
  Vec3 direction = eigen.eigenvectors().col(2).normalized();
  if (direction.dot(along) < 0) direction = -direction;
  Axis axis;
  axis.point = mean;
  axis.direction = direction;
  return axis;
}

// The farthest surface crossing along the ray origin + t * direction, t in (0, maxT]; NaN when none
// (Moller-Trumbore over every triangle: two rays per measurement do not pay for a ray-casting structure).
double lastCrossing(const Mesh& mesh, const Vec3& origin, const Vec3& direction, double maxT) {
  double best = std::numeric_limits<double>::quiet_NaN();
  for (const Tri& tri : mesh.triangles) {
    const Vec3& a = mesh.positions[tri[0]];
    const Vec3 e1 = mesh.positions[tri[1]] - a, e2 = mesh.positions[tri[2]] - a;
    const Vec3 p = direction.cross(e2);
    const double det = e1.dot(p);
    if (std::abs(det) < 1e-14) continue;
    const Vec3 s = origin - a;
    const double u = s.dot(p) / det;
    if (u < 0 || u > 1) continue;
    const Vec3 q = s.cross(e1);
    const double v = direction.dot(q) / det;
    if (v < 0 || u + v > 1) continue;
    const double t = e2.dot(q) / det;
    if (t > 1e-9 && t <= maxT && !(t <= best)) best = t;
  }
  return best;
}

// The girth of the piece around the axis point at parameter u (plane perpendicular to the axis); NaN when
// the plane finds none.
double girthAlong(const Mesh& mesh, const Axis& axis, double u) {
  const Section s = cut(mesh, axis.point + u * axis.direction, axis.direction);
  const int piece = pieceAround(s, kLimbRadius, true);
  return piece < 0 ? std::numeric_limits<double>::quiet_NaN() : hullPerimeter(s, piece);
}

}  // namespace

Result<Axis> limbAxis(const Mesh& mesh, const Vec3& from, const Vec3& to, double s0, double s1,
                      const char* what) {
  const Vec3 along = (to - from).normalized();
  std::vector<Vec3> plane(kAxisSections);
  for (int k = 0; k < kAxisSections; ++k)
    plane[k] = from + (s0 + (s1 - s0) * k / (kAxisSections - 1)) * (to - from);
  Vec3 normal = along;
  Axis axis;
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<Vec3> centroids;
    for (const Vec3& p : plane) {
      const Section s = cut(mesh, p, normal);
      const int piece = pieceAround(s, kLimbRadius, true);
      if (piece >= 0) centroids.push_back(hullCentroid(s, piece));
    }
    if (centroids.size() < 3)
      return Error(ErrorCode::kFailedPrecondition,
                   std::string("measure: ") + what + ": only " + std::to_string(centroids.size()) + " of " +
                       std::to_string(kAxisSections) + " sections across the limb found it");
    axis = fitLine(centroids, along);
    // Cut again across the fitted axis, at the same places along it.
    normal = axis.direction;
    for (Vec3& p : plane)
      p = axis.point + (p - axis.point).dot(axis.direction) * axis.direction;
  }
  return axis;
}

Result<ArmLandmarks> armLandmarks(const Mesh& whole, const Vec3& shoulder, const Vec3& elbow,
                                  const Vec3& wrist, double lateral, const char* side) {
  const std::string arm = std::string("the ") + side + " arm";
  // The arm's region: cuts and the ray search only look at it.
  const Vec3 hand = wrist + 0.5 * (wrist - elbow);
  const Mesh mesh = trianglesWhere(whole, [&](const Vec3& a, const Vec3& b, const Vec3& c) {
    for (const Vec3* p : {&a, &b, &c})
      if (distanceToSegment(*p, shoulder, elbow) < 0.18 || distanceToSegment(*p, elbow, hand) < 0.12)
        return true;
    return false;
  });
  STATION_ASSIGN_OR_RETURN(const Axis upper,
                           limbAxis(mesh, shoulder, elbow, 0.35, 0.75, (arm + "'s upper arm").c_str()));
  STATION_ASSIGN_OR_RETURN(const Axis fore,
                           limbAxis(mesh, elbow, wrist, 0.2, 0.8, (arm + "'s forearm").c_str()));
  ArmLandmarks out;
  out.upperAxis = upper.direction;

  // Elbow: the closest approach of the two axes; nearly straight arms (under 4 degrees), where that point
  // slides along the arm, take the axes' points nearest the elbow joint.
  const double b = upper.direction.dot(fore.direction);
  const Vec3 w = upper.point - fore.point;
  const double denom = 1 - b * b;
  const double minSin = std::sin(4.0 * 3.14159265358979323846 / 180.0);
  auto onUpper = [&](const Vec3& p) {
    return upper.point + (p - upper.point).dot(upper.direction) * upper.direction;
  };
  auto onFore = [&](const Vec3& p) {
    return fore.point + (p - fore.point).dot(fore.direction) * fore.direction;
  };
  out.elbow = 0.5 * (onUpper(elbow) + onFore(elbow));
  if (denom > minSin * minSin) {
    const double d = upper.direction.dot(w), e = fore.direction.dot(w);
    const double t = (b * e - d) / denom, s = (e - b * d) / denom;
    const Vec3 crossing = 0.5 * (upper.point + t * upper.direction + fore.point + s * fore.direction);
    if ((crossing - elbow).norm() < 0.1) out.elbow = crossing;
  }

  // Wrist: where the hand begins. Across the forearm's axis from 5 cm before the wrist joint to 4 cm past it
  // (5 mm steps), the narrowest section, then, going on towards the hand, the section where the girth has
  // risen kHandRise above that narrowest one (interpolated between the steps): the heel of the hand. The
  // narrowest section alone slid along the flat bottom of the crease: a range scan fills the crease by a
  // millimetre or so (its noise, the fused surface's rounding), the girth profile there is flat to 2-5 mm
  // over 2 cm, and the minimum of a scanned wrist sat 5-10 mm before the truth's; the rise onto the hand is
  // steep (about 2 mm of girth per mm) and moves with neither. Without such a rise in the range, the
  // narrowest section (parabola-refined) stands.
  const double uw = (wrist - fore.point).dot(fore.direction);
  constexpr double kStep = 0.005;
  constexpr double kHandRise = 0.012;
  std::vector<double> u, g;
  for (double x = uw - 0.05; x <= uw + 0.04 + 1e-9; x += kStep) {
    const double girth = girthAlong(mesh, fore, x);
    if (std::isfinite(girth)) {
      u.push_back(x);
      g.push_back(girth);
    }
  }
  if (u.empty())
    return Error(ErrorCode::kFailedPrecondition,
                 "measure: " + arm + ": no section across the forearm by the wrist");
  std::size_t k = 0;
  for (std::size_t i = 1; i < g.size(); ++i)
    if (u[i] <= uw + 0.02 + 1e-9 && g[i] < g[k]) k = i;
  double uBest = u[k];
  if (k > 0 && k + 1 < g.size() && u[k + 1] - u[k - 1] < 2.5 * kStep) {
    const double curvature = g[k - 1] - 2 * g[k] + g[k + 1];
    if (curvature > 1e-12) uBest += 0.5 * kStep * (g[k - 1] - g[k + 1]) / curvature;
  }
  for (std::size_t i = k + 1; i < g.size(); ++i) {
    if (u[i] - u[i - 1] > 1.5 * kStep) break;  // a gap in the sections: the rise is not traced
    if (g[i] >= g[k] + kHandRise) {
      const double f = (g[k] + kHandRise - g[i - 1]) / (g[i] - g[i - 1]);
      uBest = u[i - 1] + f * (u[i] - u[i - 1]);
      break;
    }
  }
  out.wrist = fore.point + uBest * fore.direction;

  // Shoulder point: the top of the shoulder straight above the armpit. The armpit is where the arm's
  // section across its axis stops being a loop of its own (it joins the shoulder's and the torso's):
  // bisected between the upper arm's middle and 5 cm past the shoulder joint. Up from the arm's innermost
  // skin point there, the last skin crossing is the shoulder's top.
  if (std::abs(upper.direction.y()) < 0.2)
    return Error(ErrorCode::kFailedPrecondition,
                 "measure: " + arm +
                     ": the upper arm is raised within 12 degrees of horizontal; the shoulder "
                     "point is found for arms hanging or held out in the booth's A stance");
  const double uMid = (0.5 * (shoulder + elbow) - upper.point).dot(upper.direction);
  const double midGirth = girthAlong(mesh, upper, uMid);
  if (!std::isfinite(midGirth))
    return Error(ErrorCode::kFailedPrecondition,
                 "measure: " + arm + ": no section across the upper arm's middle");
  struct Level {
    bool own = false;           // the arm's section is a closed loop of its own
    Vec3 inner = Vec3::Zero();  // its innermost point (towards the body's middle)
  };
  auto level = [&](double at) {
    const Section s = cut(mesh, upper.point + at * upper.direction, upper.direction);
    const int piece = pieceAround(s, kLimbRadius, true);
    Level l;
    if (piece < 0 || hullPerimeter(s, piece) > 1.6 * midGirth) return l;
    l.own = true;
    double innermost = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < s.a.size(); ++i) {
      if (s.piece[i] != piece) continue;
      for (const Eigen::Vector2d& q : {s.a[i], s.b[i]}) {
        const Vec3 p = s.origin + q.x() * s.e1 + q.y() * s.e2;
        if (lateral * p.x() < innermost) {
          innermost = lateral * p.x();
          l.inner = p;
        }
      }
    }
    return l;
  };
  double uOwn = uMid, uJoined = (shoulder - upper.point).dot(upper.direction) - 0.05;
  Level below = level(uOwn);
  if (!below.own)
    return Error(
        ErrorCode::kFailedPrecondition,
        "measure: " + arm + ": the upper arm's middle is no loop of its own; the armpit is not found");
  if (level(uJoined).own)
    return Error(ErrorCode::kFailedPrecondition,
                 "measure: " + arm + ": the arm does not join the body up to 5 cm past the shoulder joint");
  for (int step = 0; step < 12; ++step) {
    const double at = 0.5 * (uOwn + uJoined);
    const Level l = level(at);
    if (l.own) {
      uOwn = at;
      below = l;
    } else {
      uJoined = at;
    }
  }
  // Up from 5 mm inside the arm's inner skin at the axis' depth (the armpit's innermost point itself wanders
  // front to back across the hollow by centimetres; the shoulder's top is a ridge, flattest at mid-depth).
  const Vec3 onAxis = upper.point + uOwn * upper.direction;
  const Vec3 start(below.inner.x() + lateral * 0.005, below.inner.y() + 0.002, onAxis.z());
  // The last crossing: skin folded inside the armpit or the shoulder is passed on the way up.
  const double t = lastCrossing(mesh, start, Vec3::UnitY(), 0.2);
  if (!std::isfinite(t))
    return Error(ErrorCode::kFailedPrecondition,
                 "measure: " + arm + ": no shoulder top within 20 cm above the armpit");
  out.shoulder = start + t * Vec3::UnitY();
  return out;
}

}  // namespace station::measure::detail
