#pragma once
// Does the avatar animate cleanly? A clip played on the avatar and, with the same joint rotations, on the
// generic body (linear blend skinning, what the exports' viewers use): a triangle facing away from the same
// triangle of the posed generic body is a fold the visitor's shape added. Folds the generic body itself makes
// in a pose are not counted (they are the structure's, measured by tests/fitting/animation).

#include <cstddef>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "core/result.h"
#include "fitting/animation/motion.h"
#include "fitting/avatar/avatar.h"
#include "fitting/body/generic_body.h"

namespace station::avatar {

// Folds of one clip on one avatar.
struct MotionFolds {
  std::size_t framesChecked = 0;
  std::size_t framesWithFolds = 0;                    // frames with at least one folded triangle
  std::size_t totalFolded = 0;                        // folded triangles summed over the frames checked
  std::size_t worstFolded = 0;                        // most folded triangles in one frame
  std::size_t worstFrame = 0;                         // index of that frame in the clip (0 when none folds)
  std::map<std::string, std::size_t> worstBySegment;  // folded triangles of the worst frame by segment
  std::vector<std::uint32_t> worstTriangles;          // and their indices (generic body triangles)
  std::vector<std::uint32_t> framesFolding;           // per triangle: frames in which it folds
  std::map<std::string, std::size_t> totalBySegment;  // folded triangle-frames over the clip by segment
  std::vector<std::uint32_t> foldsPerFrame;           // per frame checked: triangles folded
};

// One clip checked again and again on one avatar skeleton while its skin changes (post-processing's
// untangling): the joint transforms of both bodies and, with `keepGeneric`, the posed generic body's
// triangle normals (12 bytes per triangle and frame) are computed once.
class MotionFoldCheck {
 public:
  // Every `step`-th frame (step >= 1) of `motion` (joints by H-Anim name, as retargetBvh and the built-in
  // walk give them) on an avatar with these rest joint centres. Errors name a bad step or motion.
  static Result<MotionFoldCheck> prepare(const body::GenericBody& generic,
                                         std::span<const Vec3> avatarCentres, const animation::Motion& motion,
                                         std::size_t step, bool keepGeneric);
  // The folds of the avatar skin `restPositions` (one per generic vertex). With `only` (one flag per
  // checked frame, frameCount() of them), the frames flagged 0 are skipped and count as folding nothing.
  Result<MotionFolds> run(std::span<const Vec3> restPositions, std::span<const std::uint8_t> only = {}) const;
  // Frames checked (every step-th of the clip).
  std::size_t frameCount() const { return frames_.size(); }

 private:
  const body::GenericBody* generic_ = nullptr;
  std::vector<Vec3> avatarCentres_;
  std::vector<std::size_t> frames_;  // clip frame index of each checked frame
  std::vector<std::vector<Eigen::Isometry3d>> avatarWorld_, genericWorld_;  // per checked frame
  std::vector<std::vector<Eigen::Vector3f>> genericNormals_;                // per checked frame (keepGeneric)
  std::vector<animation::SkinInfluence> influences_;
};

// Plays every `step`-th frame of `motion` on `fitted` and on `generic` and counts the avatar's folds (one
// MotionFoldCheck run). Errors name a bad step, an invalid motion or an avatar whose sizes do not match.
Result<MotionFolds> motionFolds(const body::GenericBody& generic, const FittedBody& fitted,
                                const animation::Motion& motion, std::size_t step = 1);

}  // namespace station::avatar
