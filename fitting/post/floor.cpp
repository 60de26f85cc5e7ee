// Floor contact: the visitor stands on the floor, so no skin lies below it. Range heads never see the soles
// (the fused scan stops ~1 cm above the floor), and alignment, posture and projection can leave the unseen
// soles under it; they are put back on the standing surface, which is where a standing foot's sole is.
#include <algorithm>

#include "fitting/post/post_internal.h"

namespace station::post::detail {

void liftOntoFloor(const PostOptions& options, std::vector<Vec3>& positions, PostReport& report) {
  for (Vec3& p : positions) {
    const double depth = options.floorHeight - p.y();
    if (!(depth > 0)) continue;
    p.y() = options.floorHeight;
    ++report.floorVerticesLifted;
    report.floorMaxLift = std::max(report.floorMaxLift, depth);
  }
}

}  // namespace station::post::detail
