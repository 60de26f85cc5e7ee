#pragma once
// The photo views of a simulated booth (photo, empty-booth plate, calibrated camera per photo camera), as
// photoClone takes them: shared by the photo tests and the photo bench.

#include <vector>

#include "fitting/photo/photo_clone.h"
#include "sim/booth.h"

namespace station::photo::testing {

inline std::vector<PhotoView> viewsOf(const sim::SimBooth& b) {
  std::vector<PhotoView> views;
  for (std::size_t i = 0; i < b.rig().photos.size(); ++i) {
    PhotoView v;
    v.name = b.rig().photos[i].name;
    v.camera = b.rig().photos[i].camera;
    v.image = **b.photo(i);
    v.plate = *b.backgroundPlate(i);
    views.push_back(std::move(v));
  }
  return views;
}

}  // namespace station::photo::testing
