// The "fitting.photo" config section: schema and PhotoOptions from a validated Config.
#include "fitting/photo/photo_clone.h"

namespace station::photo {

ConfigSchema photoConfigSchema() {
  const PhotoOptions d;
  ConfigSchema s;
  s.addDouble("fitting.photo.difference_threshold", d.differenceThreshold, 1, 255, "",
              "foreground when max |photo - plate| over R, G, B exceeds this");
  s.addInt("fitting.photo.morphology_radius", d.morphologyRadius, 0, 20, "px",
           "radius of the open/close that cleans the silhouette");
  s.addDouble("fitting.photo.min_person_fraction", d.minPersonFraction, 0.0001, 0.9, "",
              "smallest person component, fraction of the image (smaller = no person)");
  s.addDouble("fitting.photo.second_person_ratio", d.secondPersonRatio, 0.01, 1, "",
              "a second component this large relative to the first means two people");
  s.addDouble("fitting.photo.min_brightness", d.minBrightness, 0, 255, "",
              "mean luminance below this: photo too dark (error)");
  s.addDouble("fitting.photo.warn_brightness", d.warnBrightness, 0, 255, "",
              "mean luminance below this: photo dim (warning)");
  s.addDouble("fitting.photo.plane_cell", d.planeCellMetres, 0.001, 0.02, "m",
              "cell of the world-plane resampling for feature detection");
  s.addInt("fitting.photo.fine_iterations", d.fineIterations, 0, 10, "",
           "passes of the contour fit to the silhouette edges");
  s.addDouble("fitting.photo.max_contour_scale", d.maxContourScale, 1.01, 4, "",
              "largest scale of a contour per pass (and 1/this the smallest)");
  s.addDouble("fitting.photo.occlusion_factor", d.occlusionFactor, 1.01, 5, "",
              "a silhouette edge this far beyond the contour belongs to another body part");
  s.addInt("fitting.photo.texture_size", d.textureSize, 16, 8192, "texels", "texture atlas width and height");
  s.addDouble("fitting.photo.min_view_cosine", d.minViewCosine, 0, 1, "",
              "a texel takes colour from a view only above this viewing cosine");
  s.addBool("fitting.photo.fit_face", d.fitFace,
            "fit the head to the face views (else the body views); false keeps the rough fit's head");
  s.addBool("fitting.photo.texture", d.texture, "build the texture atlas from the photos");
  s.addBool("fitting.photo.fit_hands", d.fitHands,
            "turn each hand at the wrist to the silhouettes (photo-only sessions: with a scan to refine onto "
            "the hands are fitted to it from the straight hand); false: it hangs straight on the forearm");
  s.addBool("fitting.photo.fit_foot_tops", d.fitFootTops,
            "fit each foot's top in the other side view, where it is the far foot (the near view's foot top "
            "is the far foot's edge; photo-only sessions: with a scan to refine onto the feet are fitted to "
            "it); false: each foot fitted to its own side view only");
  s.addBool(
      "fitting.photo.fit_shoulder_tops", d.fitShoulderTops,
      "move each shoulder's top between the neck and the acromion onto the front silhouette's upper edge "
      "(photo-only sessions: with a scan to refine onto, refinement shapes the shoulder); false: the "
      "generic body's shoulder slope stays");
  s.addDouble("fitting.photo.max_hand_turn", d.maxHandTurnDeg, 0, 120, "deg",
              "largest wrist turn the hand fit may choose");
  return s;
}

Result<PhotoOptions> photoOptionsFromConfig(const Config& c) {
  PhotoOptions o;
  o.differenceThreshold = c.getDouble("fitting.photo.difference_threshold");
  o.morphologyRadius = static_cast<int>(c.getInt("fitting.photo.morphology_radius"));
  o.minPersonFraction = c.getDouble("fitting.photo.min_person_fraction");
  o.secondPersonRatio = c.getDouble("fitting.photo.second_person_ratio");
  o.minBrightness = c.getDouble("fitting.photo.min_brightness");
  o.warnBrightness = c.getDouble("fitting.photo.warn_brightness");
  o.planeCellMetres = c.getDouble("fitting.photo.plane_cell");
  o.fineIterations = static_cast<int>(c.getInt("fitting.photo.fine_iterations"));
  o.maxContourScale = c.getDouble("fitting.photo.max_contour_scale");
  o.occlusionFactor = c.getDouble("fitting.photo.occlusion_factor");
  o.textureSize = static_cast<int>(c.getInt("fitting.photo.texture_size"));
  o.minViewCosine = c.getDouble("fitting.photo.min_view_cosine");
  o.fitFace = c.getBool("fitting.photo.fit_face");
  o.texture = c.getBool("fitting.photo.texture");
  o.fitHands = c.getBool("fitting.photo.fit_hands");
  o.maxHandTurnDeg = c.getDouble("fitting.photo.max_hand_turn");
  o.fitFootTops = c.getBool("fitting.photo.fit_foot_tops");
  o.fitShoulderTops = c.getBool("fitting.photo.fit_shoulder_tops");
  if (o.warnBrightness < o.minBrightness) {
    return Error(ErrorCode::kInvalidArgument,
                 "fitting.photo.warn_brightness must be >= fitting.photo.min_brightness");
  }
  return o;
}

}  // namespace station::photo
