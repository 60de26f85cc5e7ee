#pragma once
// Shape of photo-cloning: posture from the features, rough per-part scaling of the generic body from
// matched features (photo vs the posed generic body seen by the same cameras), and the fine fit of every
// contour to the silhouette edges in the front and side views.

#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "fitting/avatar/avatar.h"
#include "fitting/photo/features.h"
#include "fitting/photo/photo_clone.h"
#include "fitting/photo/plane_features.h"

namespace station::photo {

// One calibrated view with its silhouette, for fitting.
struct FitView {
  const CameraModel* camera = nullptr;
  const ImageGray8* mask = nullptr;
  double occlusionFactor = 0.0;  // > 0: overrides PhotoOptions::occlusionFactor for this view
  // Contours whose centre lies above this height (world y, m) are not fitted to this view: e.g. the torso
  // above the armpits in the front view, where the silhouette's edge is the arm's, not the torso's.
  double maxContourHeight = std::numeric_limits<double>::infinity();
  // Contours whose centre lies above this height may only narrow in this view (scale in [0.95, 1] per pass):
  // e.g. the torso above the armpits in the front view, whose silhouette edge is the arm's where it lies
  // beyond the torso, and the shoulder's slope or the neck's where it lies inside.
  double shrinkOnlyAbove = std::numeric_limits<double>::infinity();
  // Optional, per vertex: 1 for the vertices of parts that can lie over the fitted contours in this view
  // (arms and hands over the torso in the side views, hands beside the thighs). A contour side whose
  // silhouette edge such a part may make (its projection reaches that side's edge at the contour's height)
  // is not fitted to this view; it takes the scale interpolated from the contours above and below.
  const std::vector<std::uint8_t>* occluders = nullptr;
  // Only the contour side facing up (world +y) is fitted to this view, and it may only narrow, on contours
  // whose fitting direction is within 45 degrees of the vertical; the other side keeps its shape. E.g. a
  // foot's top in the other side view, where it is the far foot and shows above the near one.
  bool upperSideOnly = false;
};

// The pose of the generic skeleton for a posture (shoulders, elbows, hips), root translation zero.
animation::Pose poseFromPosture(const Posture& posture);

// Posture angles measured on front features (plane coordinates): arm angle along the upper arm's outer
// edge and leg angle thigh -> ankle from the vertical, degrees (left/right of the visitor, + = away from the
// body).
struct LimbAngles {
  double lArm = 0, rArm = 0, lLeg = 0, rLeg = 0;
  double lArmAxis = 0,
         rArmAxis = 0;          // arm angle along the centreline of the arm apart from the torso (NaN: none)
  double lBend = 0, rBend = 0;  // forearm edge angle minus upper-arm edge angle (+ = outward), degrees
  bool lArmValid = false, rArmValid = false, lLegValid = false, rLegValid = false;
  bool lBendValid = false, rBendValid = false;
};
LimbAngles limbAngles(const std::vector<PlaneFeature>& front);

// Rough fit: the generic rest shape and joints scaled per part so that the features of the posed generic
// body (`genericFront`, `genericSide`) move onto the photo's (`photoFront`, `photoSide`). Returns the
// FittedBody with the posture's pose and the root translation that puts the body where the photo shows it.
avatar::FittedBody roughFit(const body::GenericBody& generic, const Posture& posture,
                            const std::vector<PlaneFeature>& genericFront,
                            const std::vector<PlaneFeature>& genericSide,
                            const std::vector<PlaneFeature>& photoFront,
                            const std::vector<PlaneFeature>& photoSide);

// Puts the hips at the middle of the body's depth at their height and the knees at the centres of their
// boundary rings of the fitted rest shape, and recomputes the rest shape from `capture` (which stays where
// the photos say).
Status placeLimbJoints(const body::GenericBody& generic, avatar::FittedBody& fitted,
                       std::span<const Vec3> capture);

// Fine fit: moves capture positions so every contour of `segments` matches the silhouette extents in the
// views (left views used for segments at x >= 0, right views for x < 0; `views` = {front, left, right},
// entries may be null). Scales each contour in its plane, separately on both sides of its centre.
void fitContours(const body::GenericBody& generic, std::span<const int> segments, const FitView& front,
                 const FitView& left, const FitView& right, const PhotoOptions& options,
                 std::vector<Vec3>& capture);

}  // namespace station::photo
