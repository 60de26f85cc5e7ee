#pragma once
// Hand orientation of photo-cloning: the generic hand hangs straight on the forearm, the visitor's is bent
// and turned at the wrist. Each hand is turned about its wrist centre so that the avatar's whole silhouette
// around the hand matches the photo silhouettes (front view and the hand's side view), and the turn goes
// into the pose (the wrist's rotation), so the rest shape keeps a straight generic hand.

#include <span>

#include "core/camera.h"
#include "core/image.h"
#include "fitting/avatar/avatar.h"
#include "fitting/body/generic_body.h"

namespace station::photo {

// One calibrated silhouette for the hand fit (entries may be null: the view is not used).
struct HandView {
  const CameraModel* camera = nullptr;
  const ImageGray8* mask = nullptr;
};

// What the hand fit did, per hand (0 = left, 1 = right).
struct HandFitReport {
  double turnDeg[2] = {0, 0};       // angle of the wrist turn found
  long mismatchBefore[2] = {0, 0};  // pixels where avatar and photo silhouettes differ near the hand
  long mismatchAfter[2] = {0, 0};   // the same after the turn (and the thumb's)
  double thumbTurnDeg[2] = {0, 0};  // angle of the thumb's turn about its base (after the wrist's)
};

// Turns each hand of `fitted` (whose wrist and finger rotations must be identity, as the rough fit leaves
// them) about its wrist centre, at most `maxTurnDeg`, to minimise the pixels where the avatar's silhouette
// (`capture`, the LBS skin of `fitted`) and the photo's differ in a window around the hand, summed over the
// front view, the hand's own side view (`left` for the left hand, `right` for the right one; the other
// side view when that one is missing) and the other side view (where the hand shows behind the body's other
// side); then turns each thumb about its base (l/r_thumb1, at most 90 degrees) the same way, from several
// starts (no turn and 45 degrees about each world axis either way: the thumb's mismatch has local minima).
// The turns go into fitted.pose (the wrist's and thumb1's rotations) and `capture` is recomputed from them. A
// hand whose views see nothing of it keeps its orientation.
Result<HandFitReport> fitHands(const body::GenericBody& generic, const HandView& front, const HandView& left,
                               const HandView& right, double maxTurnDeg, avatar::FittedBody& fitted,
                               std::vector<Vec3>& capture);

}  // namespace station::photo
