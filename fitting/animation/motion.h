#pragma once
// Motion on H-Anim joints: per frame a local rotation per joint (relative to the default pose) and a root
// translation; sampling at any time (slerp) and resampling to another frame rate.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "core/result.h"
#include "fitting/animation/skeleton.h"

namespace station::animation {

// A clip on named joints. Frame i is at time i / fps; the clip lasts (frameCount - 1) / fps seconds.
struct Motion {
  std::string name;                           // clip name (file stem or "builtin:...")
  double fps = 30;                            // frames per second, > 0
  std::vector<std::string> joints;            // joint names (H-Anim 1.1), the order within a frame
  std::size_t frameCount = 0;                 // number of frames
  std::vector<Eigen::Quaterniond> rotations;  // frameCount * joints.size(), local, unit, default = identity
  std::vector<Eigen::Vector3d>
      rootTranslation;  // per frame, metres: root displacement from its default centre

  // Duration in seconds: time of the last frame.
  double durationSeconds() const { return frameCount > 1 ? static_cast<double>(frameCount - 1) / fps : 0.0; }
  // The rotations of one frame (frame < frameCount).
  std::span<const Eigen::Quaterniond> frame(std::size_t index) const {
    return {rotations.data() + index * joints.size(), joints.size()};
  }
  // Checks sizes, fps, finite values and unit quaternions; the error says what is wrong where.
  Status check() const;
};

// An empty clip of `frames` frames in the default pose on the skeleton's joints.
Motion identityMotion(const Skeleton& skeleton, std::size_t frames, double fps, const std::string& name);

// The pose at `seconds` (clamped to the clip): slerp between neighbouring frames, linear root translation.
// Rotations are in the motion's joint order.
Pose samplePose(const Motion& motion, double seconds);

// The clip resampled to `fps` (> 0, <= 1000): frames at k / fps for the same duration, rounded to the nearest
// whole frame count. Errors on a bad fps or an invalid motion.
Result<Motion> resample(const Motion& motion, double fps);

// Reorders a motion pose onto a skeleton by joint name: skeleton joints the motion lacks stay identity;
// motion joints the skeleton lacks are dropped.
Pose poseForSkeleton(const Motion& motion, const Pose& motionPose, const Skeleton& skeleton);

}  // namespace station::animation
