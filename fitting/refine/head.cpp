// Head fit: the photo clone's head moved, scaled per axis and turned onto the scan before projection.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "fitting/hanim/hanim.h"
#include "fitting/refine/stages.h"

namespace station::refine {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr float kMinWeight = 0.7f;       // head vertices fitted: skullbase weight at least this
constexpr double kTrim = 0.8;            // the closest 80 % of the pairs are used
constexpr double kRadiusFactor = 2.5;    // next search radius / trim distance of this iteration
constexpr double kMinRadius = 0.015;     // m
constexpr double kMaxStep = 0.02;        // largest translation per iteration (m)
constexpr double kMaxScaleStep = 0.04;   // largest scale change per axis and iteration
constexpr double kMaxRotationDeg = 3.0;  // largest rotation per iteration (degrees)

double partWeight(const body::SkinWeights& w, const std::vector<int>& joints) {
  double s = 0;
  for (int k = 0; k < body::kMaxInfluences; ++k)
    if (std::find(joints.begin(), joints.end(), w.joints[k]) != joints.end()) s += w.weights[k];
  return s;
}

// One part fitted as a whole: the joints whose weights make it, the joint whose capture frame gives its
// axes (moved and turned with it), and which unknowns are free. Only the head uses it now; the neck (no
// vertex is dominated by vc4/vc2) and the hands (too few confident pairs: the scales ran to their bounds)
// were tried and dropped (docs/refine/README.md).
struct Part {
  std::vector<int> joints;
  int frame = -1;
  bool moveJoint = false;         // the frame joint's centre follows the part (it must have no children)
  bool rotate = false;            // fit a turn (applied as the frame joint's rotation)
  std::size_t minPairs = 50;      // fewer trimmed pairs than this: the part is left as it is
  Vec3 freeScale = Vec3::Ones();  // 1 = the scale along this frame axis is fitted
  Vec3 freeShift = Vec3::Ones();  // 1 = the translation along this frame axis is fitted
};

struct PartFit {
  Vec3 translation = Vec3::Zero(), scale = Vec3::Ones();
  double rotationDeg = 0;
  int iterations = 0;
  std::size_t correspondences = 0;
  double before = 0, after = 0;
};

Result<PartFit> fitPart(const body::GenericBody& generic, const ScanIndex& scan, const RefineOptions& options,
                        const Part& part, avatar::FittedBody& fitted) {
  PartFit result;
  const int frame = part.frame;
  const int parent = hanim::joints()[frame].parent;
  const std::size_t n = generic.skin.positions.size();
  std::vector<double> weight(n);
  std::vector<std::uint32_t> set;
  for (std::size_t v = 0; v < n; ++v) {
    weight[v] = partWeight(generic.weights[v], part.joints);
    if (weight[v] >= kMinWeight) set.push_back(static_cast<std::uint32_t>(v));
  }
  if (set.size() < part.minPairs) return result;
  STATION_ASSIGN_OR_RETURN(const Mesh skin, avatar::captureMesh(generic, fitted));
  STATION_ASSIGN_OR_RETURN(const std::vector<Eigen::Isometry3d> world, avatar::captureJointWorld(fitted));
  // The iterations compose one affine map x -> A x + b of the part's capture skin (its normals follow by
  // A^-T); the fitted body changes once at the end.
  Eigen::Matrix3d A = Eigen::Matrix3d::Identity();
  Vec3 b0 = Vec3::Zero();
  Eigen::Matrix3d turn = Eigen::Matrix3d::Identity();  // accumulated rotation
  std::vector<Vec3f> points(set.size());
  std::vector<Vec3> normals(set.size());
  double radius = options.postureMaxDistance;
  const double lo = options.headMinScale, hi = options.headMaxScale;
  for (int it = 0; it < options.headIterations; ++it) {
    const Eigen::Matrix3d normalMap = A.inverse().transpose();
    Vec3 c = Vec3::Zero();
    for (std::size_t i = 0; i < set.size(); ++i) {
      // The final skin is blended by the part weight: so is every iteration's.
      const Vec3 x0 = skin.positions[set[i]];
      const Vec3 p = x0 + weight[set[i]] * (A * x0 + b0 - x0);
      points[i] = p.cast<float>();
      normals[i] = (normalMap * skin.normals[set[i]].cast<double>()).normalized();
      c += p;
    }
    c /= static_cast<double>(set.size());
    std::vector<ClosestPoint> closest(points.size());
    scan.caster.closestPoints(points, static_cast<float>(radius), closest);
    std::vector<std::size_t> use, unseen;
    std::vector<float> dist;
    for (std::size_t i = 0; i < set.size(); ++i) {
      if (!closest[i].found() ||
          scan.triangleNormals[closest[i].triangle].cast<double>().dot(normals[i]) < 0.5) {
        unseen.push_back(i);
        continue;
      }
      use.push_back(i);
      dist.push_back(closest[i].distance);
    }
    if (use.size() < part.minPairs) break;
    std::vector<float> sorted = dist;
    const std::size_t k = static_cast<std::size_t>(kTrim * static_cast<double>(sorted.size()));
    std::nth_element(sorted.begin(), sorted.begin() + k, sorted.end());
    const double cut = sorted[k];
    // Part axes: the frame joint's capture frame as turned so far (for the head: left, up, forward).
    const Eigen::Matrix3d axes = turn * world[frame].linear();
    // Linearised point-to-plane: n . (t + sum_k s_k (e_k . (p - c)) e_k + w x (p - c)) = n . (q - p).
    auto jacobian = [&](const Vec3& p, const Vec3& nn) {
      Eigen::Matrix<double, 9, 1> row;
      row.head<3>() = nn;
      for (int e = 0; e < 3; ++e)
        row[3 + e] = axes.col(e).dot(p - c) * axes.col(e).dot(nn);
      row.tail<3>() = (p - c).cross(nn);
      return row;
    };
    Eigen::Matrix<double, 9, 9> a = Eigen::Matrix<double, 9, 9>::Zero();
    Eigen::Matrix<double, 9, 1> b = Eigen::Matrix<double, 9, 1>::Zero();
    std::size_t used = 0;
    double before = 0;
    for (std::size_t m = 0; m < use.size(); ++m) {
      if (dist[m] > cut) continue;
      const std::size_t i = use[m];
      const Vec3 p = points[i].cast<double>();
      const Vec3 nn = scan.triangleNormals[closest[i].triangle].cast<double>();
      const Eigen::Matrix<double, 9, 1> row = weight[set[i]] * jacobian(p, nn);
      a += row * row.transpose();
      b += row * (closest[i].point.cast<double>() - p).dot(nn);
      before += dist[m];
      ++used;
    }
    // Where the scan has no surface for the part (the head top no range head sees) its skin stays where
    // the photo clone put it, weakly: otherwise the scale along an unobserved axis is free.
    for (std::size_t i : unseen) {
      const Eigen::Matrix<double, 9, 1> row = weight[set[i]] * jacobian(points[i].cast<double>(), normals[i]);
      a += options.headStayWeight * row * row.transpose();
    }
    result.correspondences = used;
    if (used < part.minPairs) break;
    if (it == 0) result.before = before / static_cast<double>(used);
    result.after = before / static_cast<double>(used);
    radius = std::clamp(kRadiusFactor * cut, kMinRadius, options.postureMaxDistance);
    // Damping: the scale and the turn are the poorly determined unknowns (a round head).
    const double lambda = a.trace() / 9.0 * 0.002 + 1e-9;
    for (int e = 0; e < 9; ++e)
      a(e, e) += lambda;
    // Fixed unknowns: their row and column are cleared (the solution there is 0).
    for (int e = 0; e < 9; ++e) {
      const bool free = e < 3 ? part.freeShift[e] > 0 : (e < 6 ? part.freeScale[e - 3] > 0 : part.rotate);
      if (free) continue;
      a.row(e).setZero();
      a.col(e).setZero();
      a(e, e) = 1.0;
      b[e] = 0.0;
    }
    Eigen::Matrix<double, 9, 1> x = a.ldlt().solve(b);
    if (!x.allFinite()) break;
    Vec3 t = axes * (axes.transpose() * x.head<3>()).cwiseProduct(part.freeShift);
    if (t.norm() > kMaxStep) t *= kMaxStep / t.norm();
    Vec3 scaleStep;
    for (int e = 0; e < 3; ++e) {
      const double s = std::clamp(1.0 + x[3 + e], 1.0 - kMaxScaleStep, 1.0 + kMaxScaleStep);
      const double total = std::clamp(result.scale[e] * s, lo, hi);
      scaleStep[e] = total / result.scale[e];
      result.scale[e] = total;
    }
    const Vec3 w = x.tail<3>();
    const double angle = std::min(w.norm(), kMaxRotationDeg * kPi / 180.0);
    const Eigen::Matrix3d rot = angle > 1e-9 ? Eigen::AngleAxisd(angle, w.normalized()).toRotationMatrix()
                                             : Eigen::Matrix3d::Identity();
    // This step's map x -> c + rot * scale * (x - c) + t, composed onto the total.
    const Eigen::Matrix3d step = rot * axes * scaleStep.asDiagonal() * axes.transpose();
    A = step * A;
    b0 = step * b0 + c + t - step * c;
    turn = rot * turn;
    result.translation += t;
    result.rotationDeg += angle * 180.0 / kPi;
    ++result.iterations;
    if (t.norm() < 2e-4 && (scaleStep - Vec3::Ones()).cwiseAbs().maxCoeff() < 1e-3 && angle < 1e-3) break;
  }
  if (result.iterations == 0) return result;
  // The part's skin goes where the map takes it, blended by the part weight; the frame joint goes with it
  // and takes the turn; the rest shape takes the scale and translation (exact inverse skinning).
  auto map = [&](const Vec3& p) -> Vec3 { return A * p + b0; };
  std::vector<Vec3> target(n);
  for (std::size_t v = 0; v < n; ++v)
    target[v] = skin.positions[v] + weight[v] * (map(skin.positions[v]) - skin.positions[v]);
  const Vec3 joint = world[frame].translation();
  if (part.moveJoint)
    fitted.restJointCentres[frame] += world[parent].linear().transpose() * (map(joint) - joint);
  if (part.rotate) STATION_TRY(rotateJointWorld(fitted, frame, turn));
  STATION_ASSIGN_OR_RETURN(fitted.restPositions, avatar::restFromCapture(generic, fitted, target));
  return result;
}

}  // namespace

Result<HeadFitResult> fitHead(const body::GenericBody& generic, const ScanIndex& scan,
                              const RefineOptions& options, avatar::FittedBody& fitted) {
  HeadFitResult result;
  Part head;
  head.joints = {*hanim::jointIndex("skullbase")};
  head.frame = head.joints[0];
  head.moveJoint = true;
  head.rotate = true;
  STATION_ASSIGN_OR_RETURN(const PartFit h, fitPart(generic, scan, options, head, fitted));
  result.translation = h.translation;
  result.scale = h.scale;
  result.rotationDeg = h.rotationDeg;
  result.iterations = h.iterations;
  result.correspondences = h.correspondences;
  result.meanDistanceBefore = h.before;
  result.meanDistanceAfter = h.after;
  return result;
}

}  // namespace station::refine
