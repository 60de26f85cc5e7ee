#include "fitting/animation/skinning.h"

#include <atomic>
#include <cmath>
#include <limits>
#include <string>

#include "core/parallel.h"

namespace station::animation {
namespace {

constexpr std::size_t kGrain = 2048;
constexpr std::size_t kNoVertex = std::numeric_limits<std::size_t>::max();

enum class VertexProblem : int { kNone, kBadJoint, kNoWeight };

Status checkSizes(const SkinBinding& b, std::span<const Eigen::Isometry3d> jointWorld) {
  if (b.influences.size() != b.restPositions.size()) {
    return Error(ErrorCode::kInvalidArgument, "skinning: " + std::to_string(b.restPositions.size()) +
                                                  " vertices but " + std::to_string(b.influences.size()) +
                                                  " influence records; they must match");
  }
  if (!b.restNormals.empty() && b.restNormals.size() != b.restPositions.size()) {
    return Error(ErrorCode::kInvalidArgument, "skinning: " + std::to_string(b.restNormals.size()) +
                                                  " normals for " + std::to_string(b.restPositions.size()) +
                                                  " vertices");
  }
  if (jointWorld.size() != b.jointRestCentres.size()) {
    return Error(ErrorCode::kInvalidArgument,
                 "skinning: " + std::to_string(jointWorld.size()) + " joint transforms but " +
                     std::to_string(b.jointRestCentres.size()) + " joint centres");
  }
  return ok();
}

// Keeps the lowest failing vertex so the message is deterministic under parallel execution.
void noteProblem(std::atomic<std::size_t>& first, std::size_t vertex) {
  std::size_t cur = first.load(std::memory_order_relaxed);
  while (vertex < cur && !first.compare_exchange_weak(cur, vertex, std::memory_order_relaxed)) {
  }
}

// Normalised weights of a vertex, or a problem. Slots with weight <= 0 are dropped.
VertexProblem vertexWeights(const SkinInfluence& inf, std::size_t jointCount, std::array<double, 4>& w) {
  double sum = 0;
  for (int k = 0; k < 4; ++k) {
    const double wk = inf.weights[k];
    if (!(wk > 0)) {
      w[k] = 0;
      continue;
    }
    if (inf.joints[k] >= jointCount) return VertexProblem::kBadJoint;
    w[k] = wk;
    sum += wk;
  }
  if (!(sum > 0) || !std::isfinite(sum)) return VertexProblem::kNoWeight;
  for (double& x : w)
    x /= sum;
  return VertexProblem::kNone;
}

Status problemError(const SkinBinding& b, std::size_t vertex, std::size_t jointCount) {
  const SkinInfluence& inf = b.influences[vertex];
  std::string detail;
  for (int k = 0; k < 4; ++k) {
    if (k) detail += ", ";
    detail += std::to_string(inf.joints[k]) + ":" + std::to_string(inf.weights[k]);
  }
  std::array<double, 4> w{};
  if (vertexWeights(inf, jointCount, w) == VertexProblem::kBadJoint) {
    return Error(ErrorCode::kInvalidArgument,
                 "skinning: vertex " + std::to_string(vertex) + " refers to a joint beyond the " +
                     std::to_string(jointCount) + " of the skeleton (joint:weight " + detail + ")");
  }
  return Error(ErrorCode::kInvalidArgument, "skinning: vertex " + std::to_string(vertex) +
                                                " has no positive finite weight (joint:weight " + detail +
                                                "); every vertex needs at least one joint");
}

Eigen::Vector3f cofactorTimes(const Eigen::Matrix3d& a, const Eigen::Vector3f& n) {
  // The cofactor matrix is det(A) * A^-T: it transforms normals correctly even for the non-rigid blended
  // matrices of LBS, and needs no inverse.
  Eigen::Matrix3d cof;
  cof.col(0) = a.col(1).cross(a.col(2));
  cof.col(1) = a.col(2).cross(a.col(0));
  cof.col(2) = a.col(0).cross(a.col(1));
  Eigen::Vector3d r = cof * n.cast<double>();
  const double len = r.norm();
  return len > 0 ? Eigen::Vector3f((r / len).cast<float>()) : n;
}

}  // namespace

std::vector<Eigen::Isometry3d> skinningTransforms(std::span<const Eigen::Isometry3d> jointWorld,
                                                  std::span<const Eigen::Vector3d> jointRestCentres) {
  std::vector<Eigen::Isometry3d> s(jointWorld.size());
  for (std::size_t j = 0; j < jointWorld.size(); ++j) {
    s[j] = jointWorld[j] * Eigen::Translation3d(-jointRestCentres[j]);
  }
  return s;
}

Status skinLbs(const SkinBinding& b, std::span<const Eigen::Isometry3d> jointWorld, SkinnedVertices& out) {
  STATION_TRY(checkSizes(b, jointWorld));
  const std::size_t n = b.restPositions.size();
  const std::size_t jointCount = jointWorld.size();
  const bool normals = !b.restNormals.empty();
  std::vector<Eigen::Matrix<double, 3, 4>> m(jointCount);
  for (std::size_t j = 0; j < jointCount; ++j) {
    m[j] = (jointWorld[j] * Eigen::Translation3d(-b.jointRestCentres[j])).matrix().topRows<3>();
  }
  out.positions.resize(n);
  if (normals) {
    out.normals.resize(n);
  } else {
    out.normals.clear();
  }
  std::atomic<std::size_t> firstBad{kNoVertex};
  parallelFor(n, kGrain, [&](std::size_t begin, std::size_t end) {
    std::array<double, 4> w{};
    for (std::size_t v = begin; v < end; ++v) {
      const SkinInfluence& inf = b.influences[v];
      if (vertexWeights(inf, jointCount, w) != VertexProblem::kNone) {
        noteProblem(firstBad, v);
        out.positions[v] = b.restPositions[v];
        if (normals) out.normals[v] = b.restNormals[v];
        continue;
      }
      // Blend as M_first + sum w_k (M_k - M_first): equal to sum w_k M_k for weights summing to one, and
      // exactly M_first when all joints agree (the default pose gives the rest positions bit for bit).
      int first = -1;
      Eigen::Matrix<double, 3, 4> blend;
      for (int k = 0; k < 4; ++k) {
        if (!(w[k] > 0)) continue;
        if (first < 0) {
          first = inf.joints[k];
          blend = m[static_cast<std::size_t>(first)];
        } else {
          blend.noalias() += w[k] * (m[inf.joints[k]] - m[static_cast<std::size_t>(first)]);
        }
      }
      out.positions[v] = blend.leftCols<3>() * b.restPositions[v] + blend.col(3);
      if (normals) out.normals[v] = cofactorTimes(blend.leftCols<3>(), b.restNormals[v]);
    }
  });
  if (firstBad.load() != kNoVertex) return problemError(b, firstBad.load(), jointCount);
  return ok();
}

Status skinDqs(const SkinBinding& b, std::span<const Eigen::Isometry3d> jointWorld, SkinnedVertices& out) {
  STATION_TRY(checkSizes(b, jointWorld));
  const std::size_t n = b.restPositions.size();
  const std::size_t jointCount = jointWorld.size();
  const bool normals = !b.restNormals.empty();
  // Unit dual quaternion per joint: real part q (rotation), dual part 0.5 * t * q (translation t).
  std::vector<Eigen::Vector4d> real(jointCount), dual(jointCount);
  for (std::size_t j = 0; j < jointCount; ++j) {
    const Eigen::Isometry3d s = jointWorld[j] * Eigen::Translation3d(-b.jointRestCentres[j]);
    const Eigen::Quaterniond q(s.rotation());
    const Eigen::Quaterniond t(0, s.translation().x(), s.translation().y(), s.translation().z());
    const Eigen::Quaterniond d = t * q;
    real[j] = q.coeffs();  // x y z w
    dual[j] = 0.5 * d.coeffs();
  }
  out.positions.resize(n);
  if (normals) {
    out.normals.resize(n);
  } else {
    out.normals.clear();
  }
  std::atomic<std::size_t> firstBad{kNoVertex};
  parallelFor(n, kGrain, [&](std::size_t begin, std::size_t end) {
    std::array<double, 4> w{};
    for (std::size_t v = begin; v < end; ++v) {
      const SkinInfluence& inf = b.influences[v];
      if (vertexWeights(inf, jointCount, w) != VertexProblem::kNone) {
        noteProblem(firstBad, v);
        out.positions[v] = b.restPositions[v];
        if (normals) out.normals[v] = b.restNormals[v];
        continue;
      }
      Eigen::Vector4d r = Eigen::Vector4d::Zero(), d = Eigen::Vector4d::Zero();
      int pivot = -1;
      for (int k = 0; k < 4; ++k) {
        if (!(w[k] > 0)) continue;
        const std::size_t j = inf.joints[k];
        // q and -q are the same rotation; blend all in the hemisphere of the first influence (shortest path).
        double wk = w[k];
        if (pivot < 0) {
          pivot = static_cast<int>(j);
        } else if (real[j].dot(real[static_cast<std::size_t>(pivot)]) < 0) {
          wk = -wk;
        }
        r += wk * real[j];
        d += wk * dual[j];
      }
      const double len = r.norm();
      r /= len;
      d /= len;
      const Eigen::Quaterniond qr(r[3], r[0], r[1], r[2]);
      const Eigen::Quaterniond qd(d[3], d[0], d[1], d[2]);
      // Kavan et al. 2008: after dividing both parts by |real|, the translation is the vector part of
      // 2 * dual * conj(real).
      const Eigen::Quaterniond tq = qd * qr.conjugate();
      const Eigen::Vector3d t = 2.0 * tq.vec();
      const Eigen::Matrix3d rot = qr.toRotationMatrix();
      out.positions[v] = rot * b.restPositions[v] + t;
      if (normals) out.normals[v] = (rot.cast<float>() * b.restNormals[v]).normalized();
    }
  });
  if (firstBad.load() != kNoVertex) return problemError(b, firstBad.load(), jointCount);
  return ok();
}

Status skin(const SkinBinding& binding, std::span<const Eigen::Isometry3d> jointWorld, SkinningMethod method,
            SkinnedVertices& out) {
  return method == SkinningMethod::kDualQuaternion ? skinDqs(binding, jointWorld, out)
                                                   : skinLbs(binding, jointWorld, out);
}

}  // namespace station::animation
