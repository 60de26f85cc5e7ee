// MotionFoldCheck: the avatar and the generic body skinned with the same rotations, frame by frame.
#include "fitting/avatar/motion_check.h"

#include "core/mesh.h"
#include "core/parallel.h"
#include "fitting/hanim/hanim.h"

namespace station::avatar {
namespace {

Eigen::Vector3f normalOf(std::span<const Vec3> p, const Tri& t) {
  return (p[t[1]] - p[t[0]]).cross(p[t[2]] - p[t[0]]).cast<float>();
}

}  // namespace

Result<MotionFoldCheck> MotionFoldCheck::prepare(const body::GenericBody& generic,
                                                 std::span<const Vec3> avatarCentres,
                                                 const animation::Motion& motion, std::size_t step,
                                                 bool keepGeneric) {
  if (step == 0) return Error(ErrorCode::kInvalidArgument, "motion check: the frame step must be at least 1");
  if (avatarCentres.size() != generic.jointCentres.size())
    return Error(ErrorCode::kInvalidArgument, "motion check: the avatar has " +
                                                  std::to_string(avatarCentres.size()) +
                                                  " joint centres, the "
                                                  "structure " +
                                                  std::to_string(generic.jointCentres.size()));
  STATION_TRY(motion.check());
  MotionFoldCheck c;
  c.generic_ = &generic;
  c.avatarCentres_.assign(avatarCentres.begin(), avatarCentres.end());
  c.influences_ = skinInfluences(generic);
  const animation::Skeleton avatarSkeleton = animation::hanimSkeletonWithCentres(avatarCentres);
  const animation::Skeleton genericSkeleton = animation::hanimSkeletonWithCentres(generic.jointCentres);
  const animation::SkinBinding genericBinding{
      generic.skin.positions, {}, c.influences_, generic.jointCentres};
  animation::SkinnedVertices posed;
  for (std::size_t f = 0; f < motion.frameCount; f += step) {
    const animation::Pose framePose{
        std::vector<Eigen::Quaterniond>(motion.frame(f).begin(), motion.frame(f).end()),
        motion.rootTranslation[f]};
    const animation::Pose pose = animation::poseForSkeleton(motion, framePose, avatarSkeleton);
    c.frames_.push_back(f);
    c.avatarWorld_.emplace_back();
    animation::evaluatePose(avatarSkeleton, pose.rotations, pose.rootTranslation, c.avatarWorld_.back());
    c.genericWorld_.emplace_back();
    animation::evaluatePose(genericSkeleton, pose.rotations, pose.rootTranslation, c.genericWorld_.back());
    if (keepGeneric) {
      STATION_TRY(animation::skinLbs(genericBinding, c.genericWorld_.back(), posed));
      std::vector<Eigen::Vector3f> normals(generic.skin.triangles.size());
      for (std::size_t t = 0; t < normals.size(); ++t)
        normals[t] = normalOf(posed.positions, generic.skin.triangles[t]);
      c.genericNormals_.push_back(std::move(normals));
    }
  }
  return c;
}

Result<MotionFolds> MotionFoldCheck::run(std::span<const Vec3> restPositions,
                                         std::span<const std::uint8_t> only) const {
  const body::GenericBody& generic = *generic_;
  if (restPositions.size() != generic.skin.positions.size())
    return Error(ErrorCode::kInvalidArgument,
                 "motion check: the avatar has " + std::to_string(restPositions.size()) +
                     " vertices, the structure " + std::to_string(generic.skin.positions.size()));
  if (!only.empty() && only.size() != frames_.size())
    return Error(ErrorCode::kInvalidArgument,
                 "motion check: the frame flags do not match the frames checked");
  const std::vector<Tri>& tris = generic.skin.triangles;
  const animation::SkinBinding avatarBinding{restPositions, {}, influences_, avatarCentres_};
  const animation::SkinBinding genericBinding{generic.skin.positions, {}, influences_, generic.jointCentres};
  // Frames are independent: each worker skins its own, then the counts are merged in frame order.
  const std::size_t frames = frames_.size();
  std::vector<std::vector<std::uint8_t>> folded(frames);
  std::vector<Status> status(frames);
  parallelFor(frames, 1, [&](std::size_t begin, std::size_t end) {
    animation::SkinnedVertices avatarPosed, genericPosed;
    for (std::size_t i = begin; i < end; ++i) {
      if (!only.empty() && !only[i]) continue;
      status[i] = animation::skinLbs(avatarBinding, avatarWorld_[i], avatarPosed);
      if (status[i] && genericNormals_.empty())
        status[i] = animation::skinLbs(genericBinding, genericWorld_[i], genericPosed);
      if (!status[i]) continue;
      folded[i].resize(tris.size());
      for (std::size_t t = 0; t < tris.size(); ++t) {
        const Eigen::Vector3f g =
            genericNormals_.empty() ? normalOf(genericPosed.positions, tris[t]) : genericNormals_[i][t];
        // Folded: facing more than 90 degrees away (a degenerate triangle of either body is not).
        folded[i][t] = normalOf(avatarPosed.positions, tris[t]).dot(g) < 0 ? 1 : 0;
      }
    }
  });
  MotionFolds out;
  out.framesFolding.assign(tris.size(), 0);
  out.foldsPerFrame.assign(frames, 0);
  for (std::size_t i = 0; i < frames; ++i) {
    STATION_TRY(status[i]);
    ++out.framesChecked;
    if (folded[i].empty()) continue;  // skipped
    std::size_t count = 0;
    for (std::size_t t = 0; t < tris.size(); ++t) {
      count += folded[i][t];
      out.framesFolding[t] += folded[i][t];
    }
    out.foldsPerFrame[i] = static_cast<std::uint32_t>(count);
    out.totalFolded += count;
    if (count > 0) ++out.framesWithFolds;
    if (count > out.worstFolded) {
      out.worstFolded = count;
      out.worstFrame = frames_[i];
      out.worstBySegment.clear();
      out.worstTriangles.clear();
      for (std::size_t t = 0; t < tris.size(); ++t) {
        if (!folded[i][t]) continue;
        ++out.worstBySegment[std::string(hanim::joints()[generic.triangleSegment[t]].segment)];
        out.worstTriangles.push_back(static_cast<std::uint32_t>(t));
      }
    }
  }
  for (std::size_t t = 0; t < tris.size(); ++t)
    if (out.framesFolding[t] > 0)
      out.totalBySegment[std::string(hanim::joints()[generic.triangleSegment[t]].segment)] +=
          out.framesFolding[t];
  return out;
}

Result<MotionFolds> motionFolds(const body::GenericBody& generic, const FittedBody& fitted,
                                const animation::Motion& motion, std::size_t step) {
  STATION_TRY(checkFitted(generic, fitted));
  STATION_ASSIGN_OR_RETURN(const MotionFoldCheck check,
                           MotionFoldCheck::prepare(generic, fitted.restJointCentres, motion, step, false));
  return check.run(fitted.restPositions);
}

}  // namespace station::avatar
