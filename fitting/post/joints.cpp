// Elbow and knee skeleton correction (paper §2.3.3): the joint centre moves to the centre of its contour,
// and the skin keeps its world position (P' = P M M'^-1, here exact inverse skinning).
#include <algorithm>
#include <string>

#include "fitting/hanim/hanim.h"
#include "fitting/post/post.h"

namespace station::post {

Result<Vec3> jointContourCentre(const body::GenericBody& generic, const avatar::FittedBody& fitted,
                                int joint) {
  if (joint < 0 || joint >= static_cast<int>(generic.segments.size()) || generic.segments[joint].empty())
    return Error(ErrorCode::kInvalidArgument,
                 "post: joint " + std::to_string(joint) + " has no skin segment; pass an elbow or knee");
  STATION_ASSIGN_OR_RETURN(const std::vector<Vec3> capture, avatar::capturePositions(generic, fitted));
  const std::vector<std::uint32_t>& ring = generic.segments[joint].contours.front();
  Vec3 c = Vec3::Zero();
  for (std::uint32_t v : ring)
    c += capture[v];
  return Vec3(c / static_cast<double>(ring.size()));
}

Result<double> moveJointCentre(const body::GenericBody& generic, avatar::FittedBody& fitted, int joint,
                               const Vec3& captureCentre) {
  if (joint <= 0 || joint >= static_cast<int>(fitted.restJointCentres.size()))
    return Error(ErrorCode::kInvalidArgument,
                 "post: cannot move joint " + std::to_string(joint) +
                     " (the root or out of range); pass an LOA-2 joint index > 0");
  if (!captureCentre.allFinite())
    return Error(ErrorCode::kInvalidArgument,
                 "post: new centre of joint " + std::to_string(joint) + " is not finite");
  STATION_ASSIGN_OR_RETURN(const std::vector<Vec3> capture, avatar::capturePositions(generic, fitted));
  STATION_ASSIGN_OR_RETURN(const std::vector<Eigen::Isometry3d> world, avatar::captureJointWorld(fitted));
  std::vector<Vec3> posed(world.size());
  for (std::size_t j = 0; j < world.size(); ++j)
    posed[j] = world[j].translation();
  posed[joint] = captureCentre;
  // Rest centres that pose (with unchanged local rotations) to these capture centres; parents come first.
  std::vector<Vec3> rest = fitted.restJointCentres;
  for (std::size_t j = 1; j < world.size(); ++j) {
    const int parent = hanim::joints()[j].parent;
    rest[j] = rest[parent] + world[parent].linear().transpose() * (posed[j] - posed[parent]);
  }
  fitted.restJointCentres = rest;
  STATION_ASSIGN_OR_RETURN(std::vector<Vec3> restSkin, avatar::restFromCapture(generic, fitted, capture));
  fitted.restPositions = std::move(restSkin);
  STATION_ASSIGN_OR_RETURN(const std::vector<Vec3> after, avatar::capturePositions(generic, fitted));
  double drift = 0;
  for (std::size_t v = 0; v < after.size(); ++v)
    drift = std::max(drift, (after[v] - capture[v]).norm());
  return drift;
}

}  // namespace station::post
