#pragma once
// The photo views of a simulated booth (photo, empty-booth plate, calibrated camera per photo camera), as
// photoClone takes them: shared by the photo tests and the photo bench.

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "fitting/avatar/avatar.h"
#include "fitting/body/generic_body.h"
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

// A photo-only booth around one MakeHuman preset at the photo bench's framing (no range heads but a small
// probe the sim needs, photos from 5 m for bodies up to 2.2 m).
inline sim::SimOptions makeHumanPhotoBooth(const std::filesystem::path& makehumanDir,
                                           const std::string& preset) {
  sim::SimOptions o;
  o.body.source = sim::BodySource::kMakeHuman;
  o.body.makehumanDir = makehumanDir;
  o.body.makehumanPreset = preset;
  o.rig.preset = sim::RigPreset::kNone;
  o.rig.extraHeads.push_back(sim::makeHead("probe", {0, 1, 2.5}, {0, 1, 0}, 64, 48, 58, 0.4, 4.0));
  o.rig.photoDistanceMetres = 5.0;
  o.rig.bodyHeightMetres = 2.2;
  return o;
}

// One MakeHuman preset photo-cloned in the photo bench's framing: the booth, its views, the clone and its
// capture mesh; `error` says what failed (empty when all went well).
struct MakeHumanClone {
  std::shared_ptr<sim::SimBooth> booth;
  std::vector<PhotoView> views;
  PhotoCloneResult clone;
  Mesh mesh;
  std::string error;
};

// The fast tests' options: no texture, the head from the body views; `fitHands` and `fitShoulderTops` as
// given.
inline MakeHumanClone cloneMakeHuman(const std::filesystem::path& makehumanDir, const std::string& preset,
                                     bool fitHands, bool fitShoulderTops = true) {
  MakeHumanClone out;
  auto booth = sim::SimBooth::create(makeHumanPhotoBooth(makehumanDir, preset));
  if (!booth) {
    out.error = booth.error().message();
    return out;
  }
  out.booth = *booth;
  out.views = viewsOf(*out.booth);
  PhotoOptions options;
  options.texture = false;
  options.fitFace = false;
  options.fitHands = fitHands;
  options.fitShoulderTops = fitShoulderTops;
  const body::GenericBody& generic = body::buildGenericBody();
  auto clone = photoClone(generic, out.views, options);
  if (!clone) {
    out.error = clone.error().message();
    return out;
  }
  out.clone = std::move(*clone);
  auto mesh = avatar::captureMesh(generic, out.clone.body);
  if (!mesh) {
    out.error = mesh.error().message();
    return out;
  }
  out.mesh = std::move(*mesh);
  return out;
}

}  // namespace station::photo::testing
