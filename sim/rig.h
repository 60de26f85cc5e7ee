#pragma once
// The simulated booth's devices: range heads and photo cameras with intrinsics and poses, from presets
// (4 or 8 towers x 2 heights, turntable with K steps) plus overrides.

#include <string>
#include <vector>

#include "core/camera.h"
#include "core/mesh.h"
#include "core/result.h"

namespace station::sim {

// One range head.
struct RangeHead {
  std::string name;             // unique, e.g. "t0_low"
  CameraModel camera;           // intrinsics, resolution and worldFromCamera
  double minRangeMetres = 0.4;  // nearest reported distance, metres
  double maxRangeMetres = 3.0;  // farthest reported distance, metres
};

// One photo camera.
struct PhotoCamera {
  std::string name;    // body_front, body_left, body_right, body_back, face_front, face_side
  CameraModel camera;  // intrinsics, resolution and worldFromCamera
};

// Rig presets: which range heads there are.
enum class RigPreset { kNone, kTowers4x2, kTowers8x2, kTurntable };

// Options of makeRig; mirrors `sim.rig`.
struct RigOptions {
  RigPreset preset = RigPreset::kTowers8x2;  // none = only the explicit heads
  double towerRadiusMetres = 1.3;            // distance of the towers from the booth axis, metres, [0.5, 5]
  std::vector<double> headHeightsMetres = {0.55, 1.35};  // heights of the heads on each tower, metres
  int turntableSteps = 12;                               // turntable preset: views per turn, [1, 360]
  int width = 640;                                       // range head resolution, pixels
  int height = 480;                                      // range head resolution, pixels
  double horizontalFovDeg = 58.0;                        // range head field of view, degrees, (0, 170)
  double minRangeMetres = 0.4;                           // range heads' nearest distance, metres
  double maxRangeMetres = 3.0;                           // range heads' farthest distance, metres
  std::vector<RangeHead> extraHeads;                     // explicit heads added after the preset's
  bool photos = true;                                    // add the six photo cameras
  int photoWidth = 1280;                                 // photo resolution, pixels
  int photoHeight = 960;                                 // photo resolution, pixels
  double photoDistanceMetres = 3.0;                      // body cameras' distance from the axis, metres
  // Tallest visitor the body views frame, metres: each frames the booth axis from 0.1 m below the floor (the
  // near foot of a wide stance is closer to the camera, so it reaches lower in the picture) to 5 cm above.
  double bodyHeightMetres = 2.0;
  double faceHeightMetres = 1.6;        // height of the face view centre, metres
  Rgb8 backdrop = Rgb8(236, 238, 240);  // booth wall colour behind the visitor
};

// The devices of one booth.
struct Rig {
  std::vector<RangeHead> heads;
  std::vector<PhotoCamera> photos;
  Rgb8 backdrop = Rgb8(236, 238, 240);
};

// Names of the presets ("none", "towers4x2", "towers8x2", "turntable") and parsing of them.
const char* rigPresetName(RigPreset preset);
Result<RigPreset> parseRigPreset(const std::string& name);

// Builds the rig; errors (naming the sim.rig key) when it has no range heads, names repeat or a camera is
// invalid.
Result<Rig> makeRig(const RigOptions& options);

// A head of the given resolution/fov at `eye` looking at `target` (world up +Y).
RangeHead makeHead(const std::string& name, const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                   int width, int height, double horizontalFovDeg, double minRange, double maxRange);

// Checks every device sees part of the body (a subsample of its vertices projects inside the image within
// range); the error names the device and says what to check.
Status checkRigSeesBody(const Rig& rig, const Mesh& body);

}  // namespace station::sim
