#pragma once
// Texture of photo-cloning: colours from the photos on the generic body's fixed UV atlas.

#include <vector>

#include "core/camera.h"
#include "core/image.h"
#include "core/mesh.h"
#include "core/result.h"
#include "fitting/body/generic_body.h"

namespace station::photo {

// One photo used for colour.
struct TextureView {
  const CameraModel* camera = nullptr;
  const ImageRgb8* image = nullptr;
  const ImageGray8* mask = nullptr;  // the visitor's silhouette: texels projecting outside it are not taken
};

// Bakes an RGB atlas (size x size, v up as in the UVs) for the body in its capture pose: every texel
// takes the colours of the views that see it (visibility by ray casting on `capture`), weighted by the
// viewing cosine squared and the view's resolution there; texels no view sees are filled from their
// neighbours (then the mean colour), and a gutter is grown around every UV island so seams do not bleed.
Result<ImageRgb8> bakeTexture(const body::GenericBody& generic, const Mesh& capture,
                              const std::vector<TextureView>& views, int size, double minViewCosine);

}  // namespace station::photo
