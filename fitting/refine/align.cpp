// Alignment of the photo-cloned body to the scan: scale + translation, then rigid point-to-plane ICP.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "fitting/refine/stages.h"

namespace station::refine {
namespace {

constexpr double kPi = 3.14159265358979323846;
// A round that changes scale, rotation (rad) and translation (m) by less than this ends its ICP stage
// (0.1 mm at one metre).
constexpr double kConverged = 1e-4;

struct Pair {
  Vec3 p, q, n;  // avatar point, scan point, scan normal
};

// Every kSampleStride-th surface-superior vertex takes part in alignment: the rigid and similarity fits
// have 4-7 unknowns, a few thousand well spread correspondences determine them as well as all ten thousand.
constexpr std::size_t kSampleStride = 3;
// After the first round the search radius shrinks to this multiple of the previous round's trim distance
// (never below kMinRadius): pairs farther than that are trimmed anyway, and a small radius lets the
// closest-point queries cull most of the scan.
constexpr double kRadiusFactor = 2.5;
constexpr double kMinRadius = 0.015;
constexpr double kCoarseRadius = 0.04;  // above this search radius alignment uses the coarse samples

std::vector<std::uint32_t> alignmentSamples(const body::GenericBody& generic) {
  std::vector<std::uint32_t> ids;
  std::size_t k = 0;
  for (std::size_t v = 0; v < generic.regions.size(); ++v) {
    if (body::isFeatureSuperior(generic.regions[v])) continue;
    if (k++ % kSampleStride == 0) ids.push_back(static_cast<std::uint32_t>(v));
  }
  return ids;
}

// Correspondences of the sampled vertices to their closest scan points within `radius`, gated by normal
// agreement, trimmed to the closest 90% (`cut` receives the trim distance).
Result<std::vector<Pair>> correspondences(const body::GenericBody& generic, const ScanIndex& scan,
                                          const avatar::FittedBody& fitted,
                                          const std::vector<std::uint32_t>& ids, double radius, double& cut) {
  STATION_ASSIGN_OR_RETURN(const Mesh skin, avatar::captureMesh(generic, fitted));
  std::vector<Vec3f> points(ids.size());
  for (std::size_t i = 0; i < ids.size(); ++i)
    points[i] = skin.positions[ids[i]].cast<float>();
  std::vector<ClosestPoint> closest(points.size());
  scan.caster.closestPoints(points, static_cast<float>(radius), closest);
  std::vector<Pair> pairs;
  std::vector<double> dist;
  for (std::size_t i = 0; i < ids.size(); ++i) {
    if (!closest[i].found()) continue;
    const Vec3f& n = scan.triangleNormals[closest[i].triangle];
    if (n.dot(skin.normals[ids[i]]) < 0.3f) continue;
    pairs.push_back({skin.positions[ids[i]], closest[i].point.cast<double>(), n.cast<double>()});
    dist.push_back(closest[i].distance);
  }
  cut = radius;
  if (pairs.size() > 20) {
    std::vector<double> sorted = dist;
    const std::size_t k = sorted.size() * 9 / 10;
    std::nth_element(sorted.begin(), sorted.begin() + k, sorted.end());
    cut = sorted[k];
    std::vector<Pair> kept;
    for (std::size_t i = 0; i < pairs.size(); ++i)
      if (dist[i] <= cut) kept.push_back(pairs[i]);
    pairs = std::move(kept);
  }
  return pairs;
}

double meanDistance(const std::vector<Pair>& pairs) {
  double s = 0;
  for (const Pair& p : pairs)
    s += (p.q - p.p).norm();
  return pairs.empty() ? 0.0 : s / static_cast<double>(pairs.size());
}

}  // namespace

void scaleFitted(avatar::FittedBody& fitted, double scale) {
  for (Vec3& p : fitted.restPositions)
    p *= scale;
  for (Vec3& c : fitted.restJointCentres)
    c *= scale;
  fitted.pose.rootTranslation *= scale;
}

void moveFitted(avatar::FittedBody& fitted, const Eigen::Matrix3d& rotation, const Vec3& translation) {
  if (fitted.restJointCentres.empty() || fitted.pose.rotations.empty()) return;
  const Vec3 rootCentre = fitted.restJointCentres[0];
  const Vec3 rootWorld = rootCentre + fitted.pose.rootTranslation;
  const Vec3 moved = rotation * rootWorld + translation;
  fitted.pose.rootTranslation = moved - rootCentre;
  fitted.pose.rotations[0] = (Eigen::Quaterniond(rotation) * fitted.pose.rotations[0]).normalized();
}

Result<AlignResult> alignToScan(const body::GenericBody& generic, const ScanIndex& scan,
                                const RefineOptions& options, avatar::FittedBody& fitted) {
  AlignResult result;
  const std::vector<std::uint32_t> ids = alignmentSamples(generic);
  // While the radius is still wide (first rounds, body far off) a third of the samples does: the queries
  // are then the most expensive and the fit the least precise anyway.
  std::vector<std::uint32_t> coarse;
  for (std::size_t i = 0; i < ids.size(); i += kSampleStride)
    coarse.push_back(ids[i]);
  double cut = options.alignMaxDistance;
  auto radius = [&] { return std::clamp(kRadiusFactor * cut, kMinRadius, options.alignMaxDistance); };
  auto samples = [&]() -> const std::vector<std::uint32_t>& {
    return radius() > kCoarseRadius && coarse.size() >= 300 ? coarse : ids;
  };
  Eigen::Matrix3d totalR = Eigen::Matrix3d::Identity();
  Vec3 totalT = Vec3::Zero();
  // Scale + translation, point-to-plane: minimise sum ((c + s (p - c) + t - q) . n)^2 (linear in s, t). The
  // first rounds solve the translation alone; each round changes the scale by at most 2 %.
  for (int it = 0; it < options.similarityIterations; ++it) {
    STATION_ASSIGN_OR_RETURN(const std::vector<Pair> pairs,
                             correspondences(generic, scan, fitted, samples(), radius(), cut));
    if (pairs.size() < 50) break;
    const bool withScale = it >= 2;
    Vec3 c = Vec3::Zero();
    for (const Pair& p : pairs)
      c += p.p;
    c /= static_cast<double>(pairs.size());
    Eigen::Matrix4d a = Eigen::Matrix4d::Zero();
    Eigen::Vector4d b = Eigen::Vector4d::Zero();
    for (const Pair& p : pairs) {
      Eigen::Vector4d row;
      // Only surfaces facing up or down inform the scale: it then measures height, which the girths of a
      // photo clone that is too wide or too thin cannot bias.
      const bool vertical = std::abs(p.n.y()) > 0.5;
      row << (withScale && vertical ? (p.p - c).dot(p.n) : 0.0), p.n.x(), p.n.y(), p.n.z();
      a += row * row.transpose();
      b += row * (p.q - p.p).dot(p.n);
    }
    a.diagonal().array() += 1e-6 * static_cast<double>(pairs.size());
    const Eigen::Vector4d x = a.ldlt().solve(b);
    if (!x.allFinite()) break;
    double s = std::clamp(1.0 + x[0], 0.98, 1.02);
    s = std::clamp(s * result.scale, options.alignMinScale, options.alignMaxScale) / result.scale;
    const Vec3 t = (1.0 - s) * c + x.tail<3>();
    scaleFitted(fitted, s);
    moveFitted(fitted, Eigen::Matrix3d::Identity(), t);
    result.scale *= s;
    totalT = s * totalT + t;
    ++result.iterations;
    if (withScale && std::abs(s - 1.0) < kConverged && x.tail<3>().norm() < kConverged) break;
  }
  // Rigid point-to-plane: linearised rotation about the centroid.
  for (int it = 0; it < options.rigidIterations; ++it) {
    STATION_ASSIGN_OR_RETURN(const std::vector<Pair> pairs,
                             correspondences(generic, scan, fitted, samples(), radius(), cut));
    if (pairs.size() < 50) break;
    Vec3 c = Vec3::Zero();
    for (const Pair& p : pairs)
      c += p.p;
    c /= static_cast<double>(pairs.size());
    Eigen::Matrix<double, 6, 6> a = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> b = Eigen::Matrix<double, 6, 1>::Zero();
    for (const Pair& p : pairs) {
      Eigen::Matrix<double, 6, 1> row;
      row.head<3>() = (p.p - c).cross(p.n);
      row.tail<3>() = p.n;
      const double r = (p.q - p.p).dot(p.n);
      a += row * row.transpose();
      b += row * r;
    }
    a.diagonal().array() += 1e-9 * static_cast<double>(pairs.size());
    const Eigen::Matrix<double, 6, 1> x = a.ldlt().solve(b);
    if (!x.allFinite()) break;
    const Vec3 w = x.head<3>();
    const double angle = w.norm();
    const Eigen::Matrix3d r =
        angle > 1e-12 ? Eigen::AngleAxisd(angle, w / angle).toRotationMatrix() : Eigen::Matrix3d::Identity();
    const Vec3 t = c - r * c + x.tail<3>();
    moveFitted(fitted, r, t);
    totalR = r * totalR;
    totalT = r * totalT + t;
    ++result.iterations;
    if (angle < kConverged && x.tail<3>().norm() < kConverged) break;
  }
  STATION_ASSIGN_OR_RETURN(const std::vector<Pair> last,
                           correspondences(generic, scan, fitted, samples(), radius(), cut));
  result.meanDistance = meanDistance(last);
  result.correspondences = last.size();
  result.translation = totalT;
  result.rotationDeg = Eigen::AngleAxisd(totalR).angle() * 180.0 / kPi;
  return result;
}

}  // namespace station::refine
