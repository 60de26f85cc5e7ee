#include "fitting/animation/skeleton.h"

#include <cmath>

#include "fitting/hanim/hanim.h"

namespace station::animation {

std::optional<std::size_t> Skeleton::find(std::string_view name) const {
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return i;
  }
  return std::nullopt;
}

Status Skeleton::check() const {
  if (names.empty()) return Error(ErrorCode::kInvalidArgument, "skeleton has no joints");
  if (parents.size() != names.size() || centres.size() != names.size()) {
    return Error(ErrorCode::kInvalidArgument, "skeleton has " + std::to_string(names.size()) + " names but " +
                                                  std::to_string(parents.size()) + " parents and " +
                                                  std::to_string(centres.size()) +
                                                  " centres; they must match");
  }
  if (parents[0] != -1)
    return Error(ErrorCode::kInvalidArgument, "skeleton joint 0 (" + names[0] + ") must be the root");
  for (std::size_t i = 1; i < names.size(); ++i) {
    if (parents[i] < 0 || static_cast<std::size_t>(parents[i]) >= i) {
      return Error(ErrorCode::kInvalidArgument, "skeleton joint " + std::to_string(i) + " (" + names[i] +
                                                    ") has parent " + std::to_string(parents[i]) +
                                                    "; parents must come before their children");
    }
  }
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (!centres[i].allFinite()) {
      return Error(ErrorCode::kInvalidArgument,
                   "skeleton joint " + names[i] + " has a NaN or infinite centre");
    }
  }
  return ok();
}

namespace {
Skeleton buildHanim() {
  Skeleton s;
  for (const hanim::JointDef& j : hanim::joints()) {
    s.names.emplace_back(j.name);
    s.parents.push_back(j.parent);
    s.centres.push_back(j.centre);
  }
  return s;
}
}  // namespace

const Skeleton& hanimSkeleton() {
  static const Skeleton s = buildHanim();
  return s;
}

Skeleton hanimSkeletonWithCentres(std::span<const Eigen::Vector3d> centres) {
  Skeleton s = hanimSkeleton();
  for (std::size_t i = 0; i < s.size() && i < centres.size(); ++i)
    s.centres[i] = centres[i];
  return s;
}

Pose identityPose(const Skeleton& skeleton) {
  Pose p;
  p.rotations.assign(skeleton.size(), Eigen::Quaterniond::Identity());
  return p;
}

void evaluatePose(const Skeleton& skeleton, std::span<const Eigen::Quaterniond> rotations,
                  const Eigen::Vector3d& rootTranslation, std::vector<Eigen::Isometry3d>& jointWorld) {
  const std::size_t n = skeleton.size();
  jointWorld.resize(n);
  // Accumulate the H-Anim Joint transforms T(c) R T(-c) (default-pose coordinates to posed ones). In the
  // default pose every factor is exactly the identity, so the joint frames land exactly on the default
  // centres and skinning returns the rest positions bit for bit.
  std::vector<Eigen::Isometry3d> accumulated(n);
  for (std::size_t j = 0; j < n; ++j) {
    const Eigen::Vector3d& c = skeleton.centres[j];
    Eigen::Isometry3d local = Eigen::Isometry3d::Identity();
    local.linear() = rotations[j].normalized().toRotationMatrix();
    local.translation() = c - local.linear() * c;
    const int parent = skeleton.parents[j];
    if (parent < 0) {
      local.translation() += rootTranslation;
      accumulated[j] = local;
    } else {
      accumulated[j] = accumulated[static_cast<std::size_t>(parent)] * local;
    }
    jointWorld[j].linear() = accumulated[j].linear();
    jointWorld[j].translation() = accumulated[j] * c;
    jointWorld[j].makeAffine();
  }
}

Result<std::vector<Eigen::Isometry3d>> evaluatePose(const Skeleton& skeleton, const Pose& pose) {
  if (pose.rotations.size() != skeleton.size()) {
    return Error(ErrorCode::kInvalidArgument, "pose has " + std::to_string(pose.rotations.size()) +
                                                  " rotations for a skeleton of " +
                                                  std::to_string(skeleton.size()) + " joints");
  }
  if (!pose.rootTranslation.allFinite()) {
    return Error(ErrorCode::kInvalidArgument, "pose root translation is NaN or infinite");
  }
  std::vector<Eigen::Isometry3d> world;
  evaluatePose(skeleton, pose.rotations, pose.rootTranslation, world);
  return world;
}

std::vector<Eigen::Vector3d> jointPositions(std::span<const Eigen::Isometry3d> jointWorld) {
  std::vector<Eigen::Vector3d> p;
  p.reserve(jointWorld.size());
  for (const auto& t : jointWorld)
    p.push_back(t.translation());
  return p;
}

}  // namespace station::animation
