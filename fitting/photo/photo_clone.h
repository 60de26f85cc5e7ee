#pragma once
// Photo-cloning (paper §2.1, DESIGN §7.1): silhouettes from the orthogonal photos, feature points on
// them, a skeleton and posture from the features, the generic body shaped to the silhouettes (rough
// per-segment scaling, then every contour fitted to the silhouette edges), the head from the face views,
// and a texture on the generic body's fixed UV atlas. Fitting never sees devices: plain images + cameras.

#include <span>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/config.h"
#include "core/image.h"
#include "core/result.h"
#include "fitting/avatar/avatar.h"
#include "fitting/body/generic_body.h"
#include "fitting/photo/features.h"

namespace station::photo {

// One photo and the empty-booth plate of the same camera. name: the rig's camera name, "front", "back",
// "left", "right", "face_front", "face_side" (the sim rig's "body_front" ... are accepted as well).
struct PhotoView {
  std::string name;
  ImageRgb8 image;     // the photo with the visitor, RGB
  ImageRgb8 plate;     // the same camera on the empty booth (same size), RGB
  CameraModel camera;  // calibrated intrinsics + pose in the world (H-Anim frame)
};

// Thresholds of photo-cloning. Every field is a key under "fitting.photo." (see photoConfigSchema()).
struct PhotoOptions {
  double differenceThreshold = 28.0;  // a pixel is foreground when max |photo - plate| over RGB exceeds it
  int morphologyRadius = 2;           // radius (px) of the open/close that cleans the mask
  double minPersonFraction = 0.01;    // smallest person component, fraction of the image area
  double secondPersonRatio = 0.25;    // a second component this large (relative to the first) = two people
  double minBrightness = 35.0;        // mean photo luminance (0..255) below this = too dark (error)
  double warnBrightness = 60.0;       // mean luminance below this = dim (warning)
  double planeCellMetres = 0.004;     // cell of the world-plane resampling used for feature detection
  int fineIterations = 3;             // passes of the contour fit to the silhouette edges
  double maxContourScale = 1.6;       // a contour is never scaled beyond [1/max, max] per pass
  double occlusionFactor = 2.2;  // an edge this much beyond the contour = another body part (legs: >= 2.2)
  int textureSize = 512;         // atlas width and height, texels
  double minViewCosine = 0.15;   // a texel takes colour from a view only above this viewing cosine
  bool fitFace = true;   // fit the head to the face views (the body views when those are missing); false: the
                         // head keeps the rough fit's shape
  bool texture = true;   // build the texture atlas
  bool fitHands = true;  // turn each hand at the wrist, then its thumb at the base, to the silhouettes
                         // (false: the hand hangs straight on the forearm)
  // Fit each foot's top in the other side view (where it is the far foot) and keep the near view's foot tops
  // from stretching up to the far foot; false: both feet fitted to their own side views only.
  bool fitFootTops = true;
  // Move each shoulder's top between the neck and the acromion onto the front silhouette's upper edge
  // (shoulder_fit.h); false: the generic body's shoulder slope stays.
  bool fitShoulderTops = true;
  double maxHandTurnDeg = 60.0;  // largest wrist turn the hand fit may choose
  // The views were rendered of a scan file, not photographed (no config key: the fit stage sets it): the
  // warnings then speak of the scan, not of a visitor to pose again.
  bool viewsOfScan = false;
};

// Every photo-cloning key ("fitting.photo.*") with defaults, ranges and one-line docs.
ConfigSchema photoConfigSchema();
// PhotoOptions from a config validated against a schema that includes photoConfigSchema().
Result<PhotoOptions> photoOptionsFromConfig(const Config& config);

// The silhouette found in one view.
struct ViewSilhouette {
  std::string view;         // canonical view name (front, left, ...)
  ImageGray8 mask;          // 255 = visitor, 0 = background, image size
  double confidence = 0.0;  // [0,1]: how clearly the visitor stands out from the plate along the outline
  double areaFraction = 0;  // visitor pixels / image pixels
};

// Wall-clock time of each step, milliseconds.
struct PhotoTimings {
  double silhouettes = 0, features = 0, shape = 0, face = 0, texture = 0, total = 0;
};

// What photo-cloning produced.
struct PhotoCloneResult {
  avatar::FittedBody body;                  // rest shape + capture pose (provenance kPhoto)
  Features features;                        // every feature, with confidence and source, and the skeleton
  ImageRgb8 texture;                        // RGB atlas on the generic UVs (AvatarExport::texture)
  std::vector<std::string> warnings;        // things the operator should look at (view + what)
  std::vector<ViewSilhouette> silhouettes;  // one per body/face view used
  PhotoTimings timings;
};

// The texture atlas baked for a body shaped since (the avatar after refinement and post-processing, in the
// photos' world frame; the fit stage bakes only this one): each silhouette's view from `views` (matched by
// canonicalViewName), the same options as photoClone's. Refinement moves the skin along the surface too (the
// elbow rings slide onto the scan's bend by up to 8 cm), and a texture baked on the photo clone would then
// sit that far along the arm.
Result<ImageRgb8> retexture(const body::GenericBody& generic, std::span<const PhotoView> views,
                            std::span<const ViewSilhouette> silhouettes, const PhotoOptions& options,
                            Mesh capture);

// Photo-clones the generic body. Needs "front" and one of "left"/"right"; "back", "face_front" and
// "face_side" are used when present. operatorFeatures: points from an edited features.json; where given
// they replace the automatic ones (and keep "source": "operator"). Errors name the view and the problem
// (no person, two people, head/feet cut off, too dark, front/side swapped, a mirrored side view, a front
// photo taken from behind, bad camera or image size).
Result<PhotoCloneResult> photoClone(const body::GenericBody& generic, std::span<const PhotoView> views,
                                    const PhotoOptions& options, const Features* operatorFeatures = nullptr);

// The canonical view name of a camera name ("body_front" -> "front"); empty when unknown.
std::string canonicalViewName(const std::string& name);

// Silhouette of a mesh seen by a camera (projected triangles filled), 255 inside: for evaluation and tests.
ImageGray8 meshSilhouette(const Mesh& mesh, const CameraModel& camera);
// Intersection over union of two masks of the same size (non-zero = inside); 0 when both are empty.
double maskIoU(const ImageGray8& a, const ImageGray8& b);

}  // namespace station::photo
