#pragma once
// A joint hierarchy with rest positions and its posing by joint rotations about world axes of the rest pose.

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "core/mesh.h"
#include "core/result.h"

namespace station::sim {

// A rotation of one joint, as given in `sim.body.pose`.
struct JointRotation {
  std::string joint;      // pose name: l_shoulder, l_elbow, l_hip, l_knee, ... (see poseJointNames())
  bool single = false;    // true: one angle about the joint's documented axis; false: Euler angles
  double angleDeg = 0.0;  // single: degrees about the documented axis (see sim/README.md)
  Eigen::Vector3d eulerDeg =
      Eigen::Vector3d::Zero();  // Euler degrees about world X, Y, Z, applied X then Y then Z
};

// A single-angle rotation of one pose joint: angleDeg about the joint's documented axis.
JointRotation singleRotation(std::string joint, double angleDeg);

// The pose names and the meaning of a single angle for each.
std::vector<std::string> poseJointNames();

// Joints with parents and rest positions (world frame of the rest pose).
class Skeleton {
 public:
  struct Joint {
    std::string name;
    int parent = -1;  // index of the parent joint, -1 for the root
    Vec3 rest = Vec3::Zero();
  };
  // Adds a joint; the parent must already exist ("" for a root).
  void add(const std::string& name, const std::string& parent, const Vec3& rest);
  // Index of a joint, -1 when absent.
  int find(const std::string& name) const;
  // Rest position of a joint (zero when absent).
  Vec3 restPosition(const std::string& name) const;
  const std::vector<Joint>& joints() const { return joints_; }

 private:
  std::vector<Joint> joints_;
};

// Which skeleton joint a pose name moves, and which child joint gives its limb direction.
struct PoseJointMap {
  std::string poseName;  // l_elbow
  std::string joint;     // the skeleton's joint (lowerarm01.L for MakeHuman)
  std::string child;     // the next joint down the limb (wrist.L), for the elbow flexion axis
};

// The posed skeleton: one rigid transform per joint (rest world -> posed world).
class SkeletonPose {
 public:
  SkeletonPose(const Skeleton& skeleton, std::vector<Eigen::Affine3d> transforms)
      : skeleton_(&skeleton), transforms_(std::move(transforms)) {}
  // Transform of a joint (identity when the joint is absent).
  const Eigen::Affine3d& worldFromRest(const std::string& joint) const;
  const Eigen::Affine3d& worldFromRest(int joint) const { return transforms_[joint]; }
  // Posed position of a joint centre.
  Vec3 position(const std::string& joint) const;

 private:
  const Skeleton* skeleton_;
  std::vector<Eigen::Affine3d> transforms_;
};

// Poses a skeleton. Each rotation turns its joint and everything below it about the joint centre, about
// axes of the rest-pose world frame, composed down the hierarchy. `where` names the config key in errors.
Result<SkeletonPose> poseSkeleton(const Skeleton& skeleton, const std::vector<JointRotation>& rotations,
                                  const std::vector<PoseJointMap>& map, const std::string& where);

}  // namespace station::sim
