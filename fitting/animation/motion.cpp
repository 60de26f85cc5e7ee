#include "fitting/animation/motion.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace station::animation {

Status Motion::check() const {
  if (!(fps > 0) || !std::isfinite(fps)) {
    return Error(ErrorCode::kInvalidArgument,
                 "motion " + name + ": fps must be positive, is " + std::to_string(fps));
  }
  if (rotations.size() != frameCount * joints.size()) {
    return Error(ErrorCode::kInvalidArgument, "motion " + name + ": " + std::to_string(rotations.size()) +
                                                  " rotations for " + std::to_string(frameCount) +
                                                  " frames x " + std::to_string(joints.size()) + " joints");
  }
  if (rootTranslation.size() != frameCount) {
    return Error(ErrorCode::kInvalidArgument,
                 "motion " + name + ": " + std::to_string(rootTranslation.size()) +
                     " root translations for " + std::to_string(frameCount) + " frames");
  }
  for (std::size_t f = 0; f < frameCount; ++f) {
    if (!rootTranslation[f].allFinite()) {
      return Error(ErrorCode::kInvalidArgument, "motion " + name + ": frame " + std::to_string(f) +
                                                    " has a NaN or infinite root translation");
    }
    for (std::size_t j = 0; j < joints.size(); ++j) {
      const Eigen::Quaterniond& q = rotations[f * joints.size() + j];
      if (!q.coeffs().allFinite() || std::abs(q.norm() - 1.0) > 1e-6) {
        return Error(ErrorCode::kInvalidArgument, "motion " + name + ": frame " + std::to_string(f) +
                                                      ", joint " + joints[j] + " is not a unit quaternion");
      }
    }
  }
  return ok();
}

Motion identityMotion(const Skeleton& skeleton, std::size_t frames, double fps, const std::string& name) {
  Motion m;
  m.name = name;
  m.fps = fps;
  m.joints = skeleton.names;
  m.frameCount = frames;
  m.rotations.assign(frames * skeleton.size(), Eigen::Quaterniond::Identity());
  m.rootTranslation.assign(frames, Eigen::Vector3d::Zero());
  return m;
}

Pose samplePose(const Motion& motion, double seconds) {
  Pose p;
  const std::size_t n = motion.joints.size();
  if (motion.frameCount == 0) {
    p.rotations.assign(n, Eigen::Quaterniond::Identity());
    return p;
  }
  const double position = std::clamp(seconds * motion.fps, 0.0, static_cast<double>(motion.frameCount - 1));
  const std::size_t i0 = std::min(static_cast<std::size_t>(std::floor(position)), motion.frameCount - 1);
  const std::size_t i1 = std::min(i0 + 1, motion.frameCount - 1);
  const double a = position - static_cast<double>(i0);
  const auto f0 = motion.frame(i0);
  const auto f1 = motion.frame(i1);
  p.rotations.resize(n);
  for (std::size_t j = 0; j < n; ++j)
    p.rotations[j] = f0[j].slerp(a, f1[j]).normalized();
  p.rootTranslation = (1 - a) * motion.rootTranslation[i0] + a * motion.rootTranslation[i1];
  return p;
}

Result<Motion> resample(const Motion& motion, double fps) {
  if (!(fps > 0) || fps > 1000 || !std::isfinite(fps)) {
    return Error(ErrorCode::kInvalidArgument,
                 "resample: frame rate must be in (0, 1000] frames per second, is " + std::to_string(fps));
  }
  STATION_TRY(motion.check());
  Motion out;
  out.name = motion.name;
  out.fps = fps;
  out.joints = motion.joints;
  const double duration = motion.durationSeconds();
  out.frameCount = motion.frameCount == 0 ? 0 : static_cast<std::size_t>(std::llround(duration * fps)) + 1;
  out.rotations.reserve(out.frameCount * out.joints.size());
  out.rootTranslation.reserve(out.frameCount);
  for (std::size_t k = 0; k < out.frameCount; ++k) {
    // The last frame lands exactly on the original end so a clip keeps its end pose.
    const double t = k + 1 == out.frameCount ? duration : std::min(duration, static_cast<double>(k) / fps);
    Pose p = samplePose(motion, t);
    out.rotations.insert(out.rotations.end(), p.rotations.begin(), p.rotations.end());
    out.rootTranslation.push_back(p.rootTranslation);
  }
  return out;
}

Pose poseForSkeleton(const Motion& motion, const Pose& motionPose, const Skeleton& skeleton) {
  Pose p = identityPose(skeleton);
  p.rootTranslation = motionPose.rootTranslation;
  if (motion.joints == skeleton.names) {
    p.rotations = motionPose.rotations;
    return p;
  }
  std::unordered_map<std::string, std::size_t> index;
  for (std::size_t j = 0; j < skeleton.size(); ++j)
    index.emplace(skeleton.names[j], j);
  for (std::size_t j = 0; j < motion.joints.size() && j < motionPose.rotations.size(); ++j) {
    const auto it = index.find(motion.joints[j]);
    if (it != index.end()) p.rotations[it->second] = motionPose.rotations[j];
  }
  return p;
}

}  // namespace station::animation
