#pragma once
// Checks that the photos are the views their names say: a side view whose toes point backwards is
// mirrored (left and right swapped, or the image flipped), and a front view whose head does not show the
// face of the face_front close-up (while the back view's does) was taken from behind.

#include <string>
#include <vector>

#include "core/camera.h"
#include "core/result.h"
#include "fitting/photo/photo_clone.h"
#include "fitting/photo/plane_features.h"

namespace station::photo {

// The side view's feet must point to +z (forward): the foot reaches farther in front of the ankle than
// behind it. `viewName` is the photo's name for the message.
Status checkSideOrientation(const PlaneMask& side, const std::string& viewName);

// The head in the front photo must look like the face in the face_front close-up (mean colour of the face
// band of the head: forehead to mouth, middle half of its width), and more so than the head in the back
// photo does: otherwise the front and back photos are swapped. No check without a back or face_front view.
Status checkFrontBack(const PhotoView& front, const ImageGray8& frontMask, const PhotoView& back,
                      const ImageGray8& backMask, const PhotoView& face, const ImageGray8& faceMask);

}  // namespace station::photo
