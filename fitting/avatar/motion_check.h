#pragma once
// Does the avatar animate cleanly? A clip played on the avatar and, with the same joint rotations, on the
// generic body (linear blend skinning, what the exports' viewers use): a triangle facing away from the same
// triangle of the posed generic body is a fold the visitor's shape added. Folds the generic body itself makes
// in a pose are not counted (they are the structure's, measured by tests/fitting/animation).

#include <cstddef>
#include <map>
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
};

// Plays every `step`-th frame (step >= 1) of `motion` (joints by H-Anim name, as retargetBvh and the
// built-in walk give them) on `fitted` and on `generic` and counts the avatar's folds. Errors name a bad
// step, an invalid motion or an avatar whose sizes do not match the structure.
Result<MotionFolds> motionFolds(const body::GenericBody& generic, const FittedBody& fitted,
                                const animation::Motion& motion, std::size_t step = 1);

}  // namespace station::avatar
