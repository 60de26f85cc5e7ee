#pragma once
// Edge-aware filtering of one depth image for fusion: a robust local plane fit per pixel (noise averaged,
// outliers and flying pixels dropped), the incidence of the fitted surface, a weight from the measurement
// uncertainty and a depth-edge flag. Internal to acquisition/fusion.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "acquisition/fusion/fusion.h"

namespace station::acquisition::detail {

// One filtered pixel; depth 0 = dropped or no return.
struct FilteredPixel {
  float depth = 0.0f;         // along the camera +Z, metres
  float weight = 0.0f;        // observation weight (incidence x uncertainty x support)
  float cosIncidence = 0.0f;  // |cos| of the angle between the pixel ray and the fitted surface normal
  std::uint8_t edge = 0;      // 1 next to a depth edge or a missing neighbour: not used for carving
};

// A view ready for integration: pinhole (+ distortion) projection and filtered pixels.
struct FilteredView {
  int width = 0;
  int height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  bool distorted = false;
  CameraModel camera;  // for distortion
  Eigen::Matrix3d cameraFromWorldR = Eigen::Matrix3d::Identity();
  Eigen::Vector3d cameraFromWorldT = Eigen::Vector3d::Zero();
  Eigen::Vector3d centreWorld = Eigen::Vector3d::Zero();
  std::vector<FilteredPixel> pixels;        // row-major
  std::vector<Eigen::Vector2f> normalised;  // undistorted (x/z, y/z) per pixel; only when distorted
  std::size_t validPixels = 0;              // returns before filtering
  std::size_t keptPixels = 0;               // pixels kept

  // Camera-frame point of a world point.
  Eigen::Vector3d toCamera(const Eigen::Vector3d& world) const {
    return cameraFromWorldR * world + cameraFromWorldT;
  }
  // Pixel index containing a camera-frame point, or -1 when outside the image or behind the camera.
  long pixelOf(const Eigen::Vector3d& cam) const;
  // Normalised undistorted coordinates of a pixel centre.
  Eigen::Vector2d normalisedOf(int x, int y) const;
};

// Filters one view (validated by the caller: image present, sizes match).
FilteredView filterView(const DepthView& view, const FusionOptions& options);

// The depth uncertainty sigma(z) of the options, metres.
inline double depthSigma(const FusionOptions& o, double z) {
  return o.sigmaBaseMetres + o.sigmaPerMetre2 * z * z;
}

}  // namespace station::acquisition::detail
