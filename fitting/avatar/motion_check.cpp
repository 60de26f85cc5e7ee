// motionFolds: the avatar and the generic body skinned with the same rotations, frame by frame.
#include "fitting/avatar/motion_check.h"

#include "core/mesh.h"
#include "fitting/hanim/hanim.h"

namespace station::avatar {

Result<MotionFolds> motionFolds(const body::GenericBody& generic, const FittedBody& fitted,
                                const animation::Motion& motion, std::size_t step) {
  if (step == 0) return Error(ErrorCode::kInvalidArgument, "motion check: the frame step must be at least 1");
  STATION_TRY(checkFitted(generic, fitted));
  STATION_TRY(motion.check());
  const animation::Skeleton avatarSkeleton = animation::hanimSkeletonWithCentres(fitted.restJointCentres);
  const animation::Skeleton genericSkeleton = animation::hanimSkeletonWithCentres(generic.jointCentres);
  const std::vector<animation::SkinInfluence> influences = skinInfluences(generic);
  const animation::SkinBinding avatarBinding{fitted.restPositions, {}, influences, fitted.restJointCentres};
  const animation::SkinBinding genericBinding{generic.skin.positions, {}, influences, generic.jointCentres};
  MotionFolds out;
  std::vector<Eigen::Isometry3d> world;
  animation::SkinnedVertices avatarPosed, genericPosed;
  for (std::size_t f = 0; f < motion.frameCount; f += step) {
    const animation::Pose framePose{
        std::vector<Eigen::Quaterniond>(motion.frame(f).begin(), motion.frame(f).end()),
        motion.rootTranslation[f]};
    const animation::Pose pose = animation::poseForSkeleton(motion, framePose, avatarSkeleton);
    animation::evaluatePose(avatarSkeleton, pose.rotations, pose.rootTranslation, world);
    STATION_TRY(animation::skinLbs(avatarBinding, world, avatarPosed));
    animation::evaluatePose(genericSkeleton, pose.rotations, pose.rootTranslation, world);
    STATION_TRY(animation::skinLbs(genericBinding, world, genericPosed));
    const std::vector<std::uint8_t> folded =
        turnedTriangles(generic.skin.triangles, genericPosed.positions, avatarPosed.positions);
    std::size_t count = 0;
    for (std::uint8_t t : folded)
      count += t;
    ++out.framesChecked;
    out.totalFolded += count;
    if (count > 0) ++out.framesWithFolds;
    if (count > out.worstFolded) {
      out.worstFolded = count;
      out.worstFrame = f;
      out.worstBySegment.clear();
      out.worstTriangles.clear();
      for (std::size_t t = 0; t < folded.size(); ++t) {
        if (!folded[t]) continue;
        ++out.worstBySegment[std::string(hanim::joints()[generic.triangleSegment[t]].segment)];
        out.worstTriangles.push_back(static_cast<std::uint32_t>(t));
      }
    }
  }
  return out;
}

}  // namespace station::avatar
