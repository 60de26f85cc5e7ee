#pragma once
// The head fit of photo-cloning (paper §2.1, the face part): a smooth deformation of the neck and head
// driven by the face_front / face_side photos. Constraints: the profile features of the side view (nose tip,
// lips, chin, forehead, top and back of the head) matched to the same detector's output on the fitted body's
// own head seen through the same camera (detector biases cancel), and the head's silhouette extents per
// height (left/right in the front view, front/back in the side view) robustly cleaned along the height. The
// displacements are spread over the head by a biharmonic spline with an affine part (smooth_field.h), faded
// to zero across the c4 segment so the neck stays joined to the trunk, and scaled down until no triangle
// turns over.

#include <functional>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/image.h"
#include "fitting/body/generic_body.h"
#include "fitting/photo/plane_features.h"

namespace station::photo {

// One calibrated view of the head with its silhouette.
struct HeadView {
  const CameraModel* camera = nullptr;
  const ImageGray8* mask = nullptr;  // 255 = visitor, the camera's size
};

// Tunables of fitHead.
struct HeadFitOptions {
  int extentPasses = 2;            // passes fitting the silhouette extents (after one feature pass)
  double rowStepMetres = 0.008;    // height between two silhouette constraints of one edge
  double smoothingMetres = 0.002;  // smoothing of every observed constraint (0 = interpolate exactly)
  double maxMoveMetres = 0.04;     // a constraint asking for more than this is ignored (a detector mismatch)
};

// What fitHead did.
struct HeadFitReport {
  bool applied = false;          // at least one pass moved the head
  double minScale = 1.0;         // smallest share kept of the feature and first silhouette pass (halved until
                                 // no triangle is turned against the shape before the fit)
  double refineScale = 1.0;      // smallest share kept of the later (refining) silhouette passes
  std::size_t turnedAtFull = 0;  // most triangles a pass's full deformation would have turned over
  int featureConstraints = 0;    // feature constraints used (all passes)
  int silhouetteConstraints = 0;      // silhouette-extent constraints used (all passes)
  double maxMoveMetres = 0;           // largest vertex move of the whole fit
  std::vector<std::string> notes;     // why a source was not used (debug log)
  std::vector<PlaneFeature> profile;  // the side photo's profile features the fit used (after `mergeProfile`)
};

// Called once with the side photo on the head's plane and the profile features detected on it; returns the
// features to fit to (e.g. with an operator's points merged in). Empty function: the detected ones.
using ProfileMerge = std::function<std::vector<PlaneFeature>(const PlaneMask& plane,
                                                             const std::vector<PlaneFeature>& detected)>;

// The views of the head fit: the face close-ups, and the body views as backups used only at heights the
// face views do not frame (a tall visitor's crown, a short one's chin) and for profile features the face_side
// view misses. Any may be left empty (no camera or no mask).
struct HeadViews {
  HeadView front, side;              // face_front, face_side (or the body views when there are no face views)
  HeadView backupFront, backupSide;  // body front and side views
};

// Deforms the neck and head vertices of `capture` (capture pose, world frame) to the views. neckY: the neck's
// height in the world (front view neck feature). With no usable view the capture is unchanged.
HeadFitReport fitHead(const body::GenericBody& generic, const HeadViews& views, double neckY,
                      const HeadFitOptions& options, std::vector<Vec3>& capture,
                      const ProfileMerge& mergeProfile = {});

}  // namespace station::photo
