#include "sim/skeleton_pose.h"

#include <cmath>
#include <numbers>
#include <utility>

namespace station::sim {
namespace {

const Eigen::Affine3d kIdentity = Eigen::Affine3d::Identity();

double radians(double deg) {
  return deg * std::numbers::pi / 180.0;
}

// The rotation a pose entry asks for, in the rest-pose world frame.
Eigen::Matrix3d rotationFor(const JointRotation& r, const Skeleton& skeleton, const PoseJointMap& map) {
  if (!r.single) {
    const Eigen::Vector3d e = r.eulerDeg;
    return (Eigen::AngleAxisd(radians(e.z()), Vec3::UnitZ()) *
            Eigen::AngleAxisd(radians(e.y()), Vec3::UnitY()) *
            Eigen::AngleAxisd(radians(e.x()), Vec3::UnitX()))
        .toRotationMatrix();
  }
  const std::string& n = r.joint;
  const double a = radians(r.angleDeg);
  const bool left = n.rfind("l_", 0) == 0;
  // Shoulders and hips: abduction (positive raises the arm / spreads the leg sideways), about world Z.
  if (n == "l_shoulder" || n == "r_shoulder" || n == "l_hip" || n == "r_hip") {
    return Eigen::AngleAxisd(left ? a : -a, Vec3::UnitZ()).toRotationMatrix();
  }
  // Elbows: flexion (positive brings the forearm forward), about (forearm direction x +Z).
  if (n == "l_elbow" || n == "r_elbow") {
    const Vec3 d = (skeleton.restPosition(map.child) - skeleton.restPosition(map.joint)).normalized();
    Vec3 axis = d.cross(Vec3::UnitZ());
    if (axis.norm() < 1e-6) axis = Vec3::UnitX();
    return Eigen::AngleAxisd(a, axis.normalized()).toRotationMatrix();
  }
  // Knees: flexion (positive moves the shank backwards); spine, neck, head, wrists, ankles: forward bend.
  // Both are a positive rotation about world +X.
  return Eigen::AngleAxisd(a, Vec3::UnitX()).toRotationMatrix();
}

}  // namespace

JointRotation singleRotation(std::string joint, double angleDeg) {
  JointRotation r;
  r.joint = std::move(joint);
  r.single = true;
  r.angleDeg = angleDeg;
  return r;
}

std::vector<std::string> poseJointNames() {
  return {"l_shoulder", "r_shoulder", "l_elbow",   "r_elbow",      "l_wrist", "r_wrist",
          "l_hip",      "r_hip",      "l_knee",    "r_knee",       "l_ankle", "r_ankle",
          "vl5",        "vc7",        "skullbase", "humanoid_root"};
}

void Skeleton::add(const std::string& name, const std::string& parent, const Vec3& rest) {
  joints_.push_back({name, parent.empty() ? -1 : find(parent), rest});
}

int Skeleton::find(const std::string& name) const {
  for (std::size_t i = 0; i < joints_.size(); ++i) {
    if (joints_[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

Vec3 Skeleton::restPosition(const std::string& name) const {
  const int i = find(name);
  return i < 0 ? Vec3::Zero() : joints_[i].rest;
}

const Eigen::Affine3d& SkeletonPose::worldFromRest(const std::string& joint) const {
  const int i = skeleton_->find(joint);
  return i < 0 ? kIdentity : transforms_[i];
}

Vec3 SkeletonPose::position(const std::string& joint) const {
  return worldFromRest(joint) * skeleton_->restPosition(joint);
}

Result<SkeletonPose> poseSkeleton(const Skeleton& skeleton, const std::vector<JointRotation>& rotations,
                                  const std::vector<PoseJointMap>& map, const std::string& where) {
  const auto& joints = skeleton.joints();
  std::vector<Eigen::Matrix3d> local(joints.size(), Eigen::Matrix3d::Identity());
  for (const JointRotation& r : rotations) {
    const PoseJointMap* m = nullptr;
    for (const PoseJointMap& entry : map) {
      if (entry.poseName == r.joint) m = &entry;
    }
    if (!m || skeleton.find(m->joint) < 0) {
      std::string allowed;
      for (const PoseJointMap& entry : map)
        allowed += (allowed.empty() ? "" : ", ") + entry.poseName;
      return Error(ErrorCode::kInvalidArgument,
                   where + "." + r.joint + ": unknown joint for this body; allowed: " + allowed);
    }
    if (!std::isfinite(r.angleDeg) || !r.eulerDeg.allFinite() || std::abs(r.angleDeg) > 180 ||
        r.eulerDeg.cwiseAbs().maxCoeff() > 180) {
      return Error(ErrorCode::kInvalidArgument,
                   where + "." + r.joint + ": angles must be within [-180, 180] degrees");
    }
    const int j = skeleton.find(m->joint);
    local[j] = rotationFor(r, skeleton, *m) * local[j];
  }
  // Joints are stored parents first, so one pass composes the hierarchy.
  std::vector<Eigen::Affine3d> transforms(joints.size(), Eigen::Affine3d::Identity());
  for (std::size_t i = 0; i < joints.size(); ++i) {
    Eigen::Affine3d about = Eigen::Affine3d::Identity();
    about.translate(joints[i].rest);
    about.rotate(local[i]);
    about.translate(-joints[i].rest);
    const Eigen::Affine3d& parent = joints[i].parent < 0 ? kIdentity : transforms[joints[i].parent];
    transforms[i] = parent * about;
  }
  return SkeletonPose(skeleton, std::move(transforms));
}

}  // namespace station::sim
