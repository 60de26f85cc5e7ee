#pragma once
// Views of a scan: stand-in photos for a session that has a scan but no working camera (a third-party
// scanner's file on its own, or a booth whose cameras all failed). The scan, placed in the H-Anim frame, is
// rendered by ray casting through cameras where the booth's body and face cameras stand (front, left, right,
// back at 3 m; the face close-ups at 1.2 m), flat-shaded in one colour over a plain backdrop, each with its
// empty plate. Photo-cloning then finds silhouettes, features and posture in them as in real photos; the
// texture is the scan's vertex colours where it has them, one skin tone where it does not.

#include <string>
#include <vector>

#include "core/camera.h"
#include "core/image.h"
#include "core/mesh.h"
#include "core/result.h"

namespace station::acquisition {

// One rendered view: a photo of the scan and the plate of the same camera (backdrop only).
struct ScanView {
  std::string name;    // photo-cloning's view name: front, left, right, back, face_front, face_side
  ImageRgb8 image;     // RGB
  ImageRgb8 plate;     // RGB, same size
  CameraModel camera;  // distortion-free, posed in the scan's (H-Anim) frame
};

// How the views are taken.
struct ScanViewOptions {
  int width = 1280;                    // pixels, > 0
  int height = 960;                    // pixels, > 0
  double bodyDistanceMetres = 3.0;     // body cameras' distance from the vertical axis, > 0
  double faceDistanceMetres = 1.2;     // face cameras' distance from the vertical axis, > 0
  bool faceViews = true;               // also render face_front and face_side
  Rgb8 backdrop = Rgb8(90, 130, 170);  // behind the scan: a mid blue, far from skin tones and grey (a
                                       // coloured scan close to it gets a green, magenta, black or white one)
  Rgb8 defaultColour = Rgb8(190, 175, 160);  // the scan's colour where it has no vertex colours
};

// Renders the views. The scan must be in the H-Anim frame (+Y up, facing +Z, floor at y = 0; what
// importScan and fusion give). Errors: an empty scan, a scan no person's height in metres.
Result<std::vector<ScanView>> renderScanViews(const Mesh& scan, const ScanViewOptions& options = {});

}  // namespace station::acquisition
