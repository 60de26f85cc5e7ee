#pragma once
// Posture of photo-cloning: shoulder and hip abduction and elbow flexion of the visitor, found by running
// the same feature detector on the photo and on the generic body posed with the current estimate (seen
// through the same cameras) and correcting the estimate from the difference, so detector biases cancel.

#include <vector>

#include "core/camera.h"
#include "core/result.h"
#include "fitting/body/generic_body.h"
#include "fitting/photo/features.h"
#include "fitting/photo/plane_features.h"

namespace station::photo {

// The posture and the features of the generic body posed with it (front and side view).
struct PostureEstimate {
  Posture posture;
  std::vector<PlaneFeature> genericFront, genericSide;
};

// The arm length ratio photo / generic posed body: shoulder (acromion) to wrist (the wrist band's centroid,
// which does not jump between rows as the narrowest sample does) in the front view, per side
// clamped to [0.75, 1.35] as the rough fit scales the arms, averaged over the sides found (1 when none).
double armScale(const std::vector<PlaneFeature>& photoFront, const std::vector<PlaneFeature>& genericFront);

// Estimates the posture from the photo's front and side plane features (`photoFront`, `photoSide`,
// detected on planes of cell `step` through `frontCamera` and `sideCamera`): a coarse iteration on one raster
// of the posed generic body, then a fine one on rasters at four sub-cell phases, whose estimates are
// averaged, so the posture is a near-continuous function of the inputs (a 0.5 mm nudge of the generic body
// or the cameras moves it by < 0.25 degrees, was up to 2.6).
Result<PostureEstimate> estimatePosture(const body::GenericBody& generic, const CameraModel& frontCamera,
                                        const CameraModel& sideCamera,
                                        const std::vector<PlaneFeature>& photoFront,
                                        const std::vector<PlaneFeature>& photoSide, double step);

}  // namespace station::photo
