#pragma once
// Skeleton (joint names, parents, default centres) and the pose evaluator: local joint rotations about
// each joint's centre, composed down the hierarchy, to world transforms of every joint.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/result.h"

namespace station::animation {

// A joint hierarchy in the H-Anim convention: centres are in the body (global) frame of the default pose,
// where every joint rotation is identity. Metres, +Y up, faces +Z, left is +X.
struct Skeleton {
  std::vector<std::string> names;        // joint names (H-Anim 1.1 for the H-Anim skeleton)
  std::vector<int> parents;              // parent index per joint, -1 for the root; parents precede children
  std::vector<Eigen::Vector3d> centres;  // default-pose joint centres, metres

  std::size_t size() const { return names.size(); }
  // Index of the joint with this name, or nullopt.
  std::optional<std::size_t> find(std::string_view name) const;
  // Checks sizes agree, there is exactly one root at index 0, parents precede children, centres are finite.
  Status check() const;
};

// The station's H-Anim LOA-2 skeleton (71 joints in the fixed export order of fitting/hanim, 1.1 names,
// the symmetric default centres of the generic body).
const Skeleton& hanimSkeleton();

// The same joints with other centres (a fitted body's joints), same order as hanimSkeleton().
Skeleton hanimSkeletonWithCentres(std::span<const Eigen::Vector3d> centres);

// One pose: a local rotation per joint (relative to the default pose, in the parent's frame, about the
// joint's centre) and the root's translation from its default centre (metres).
struct Pose {
  std::vector<Eigen::Quaterniond> rotations;  // one per joint, unit quaternions
  Eigen::Vector3d rootTranslation{0, 0, 0};   // metres, world frame
};

// The default pose of a skeleton (all rotations identity, no translation).
Pose identityPose(const Skeleton& skeleton);

// World transform of every joint: linear = the joint's accumulated rotation, translation = the posed world
// position of its centre. In the default pose these are pure translations to the default centres.
// rotations.size() must equal skeleton.size() (checked by the Result overload).
void evaluatePose(const Skeleton& skeleton, std::span<const Eigen::Quaterniond> rotations,
                  const Eigen::Vector3d& rootTranslation, std::vector<Eigen::Isometry3d>& jointWorld);
// As above, checking sizes; error when the pose does not fit the skeleton.
Result<std::vector<Eigen::Isometry3d>> evaluatePose(const Skeleton& skeleton, const Pose& pose);

// Posed world positions of the joint centres (the translations of jointWorld).
std::vector<Eigen::Vector3d> jointPositions(std::span<const Eigen::Isometry3d> jointWorld);

}  // namespace station::animation
