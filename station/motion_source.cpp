#include "station/motion_source.h"

#include "core/log.h"
#include "fitting/animation/bvh.h"
#include "fitting/animation/default_motion.h"
#include "fitting/animation/retarget.h"

namespace station {

Result<animation::Motion> loadExportMotion(const std::string& spec, double fps,
                                           std::span<const Eigen::Vector3d> centres) {
  if (spec.empty() || spec == "builtin") return animation::defaultMotion();
  STATION_ASSIGN_OR_RETURN(const animation::Bvh bvh, animation::loadBvh(spec));
  animation::RetargetOptions retarget;
  retarget.fps = fps;
  auto clip = animation::retargetBvh(bvh, retarget, animation::hanimSkeletonWithCentres(centres));
  if (!clip) return clip.error().withContext(spec);
  if (!clip->report.unknownJoints.empty()) {
    logger("station")->info("{}: {} joints not mapped to H-Anim (ignored)", spec,
                            clip->report.unknownJoints.size());
  }
  return std::move(clip->motion);
}

}  // namespace station
