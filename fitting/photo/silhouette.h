#pragma once
// Silhouettes: the visitor's mask in one photo from its difference to the empty-booth plate (OpenCV),
// cleaned, largest person-shaped component only, with a confidence; checks for the bad-input cases.

#include <string>
#include <vector>

#include "fitting/photo/photo_clone.h"

namespace station::photo {

// What kind of view a silhouette comes from (decides which frame cut-offs are errors).
enum class ViewKind { kBody, kFace };

// The silhouette of one view. Errors (naming the view): bad image/plate/camera sizes, too dark, nobody,
// two people, head or feet cut off (body views). Warnings (dim photo, face cut off) go to `warnings`.
Result<ViewSilhouette> extractSilhouette(const PhotoView& view, const std::string& canonical, ViewKind kind,
                                         const PhotoOptions& options, std::vector<std::string>& warnings);

}  // namespace station::photo
