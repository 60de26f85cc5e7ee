#pragma once
// CameraModel: pinhole intrinsics + OpenCV distortion (k1 k2 p1 p2 k3) and the camera's pose in the world.
// Camera looks down its +Z, +X right, +Y down in the image (OpenCV). World is the H-Anim frame (metres).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>

#include "core/result.h"

namespace station {

struct CameraModel {
  int width = 0;          // pixels
  int height = 0;         // pixels
  double fx = 0, fy = 0;  // focal lengths, pixels
  double cx = 0, cy = 0;  // principal point, pixels (pixel centres at integer + 0.5 is NOT assumed:
                          // pixel (u, v) covers [u, u+1) and its centre is u + 0.5)
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0;                      // OpenCV distortion coefficients
  Eigen::Isometry3d worldFromCamera = Eigen::Isometry3d::Identity();  // camera pose in the world

  // A distortion-free camera with the given horizontal field of view (degrees), centred principal point.
  static CameraModel fromFov(int width, int height, double horizontalFovDeg);
  // A camera at `eye` looking at `target` with world `up` (its -Y image axis points up).
  void lookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
              const Eigen::Vector3d& up = Eigen::Vector3d::UnitY());

  // The same camera at another resolution: width and height times `factor` (rounded, at least 1 pixel), focal
  // lengths and principal point scaled alike; pose and distortion unchanged (they act on normalised points).
  CameraModel scaled(double factor) const;

  bool hasDistortion() const { return k1 != 0 || k2 != 0 || p1 != 0 || p2 != 0 || k3 != 0; }
  // Checks sizes and focal lengths are positive and finite.
  Status validate() const;

  // Normalised undistorted coordinates (x/z, y/z) -> distorted normalised coordinates.
  Eigen::Vector2d distort(const Eigen::Vector2d& normalised) const;
  // Inverse of distort by fixed-point iteration (OpenCV's undistortPoints scheme).
  Eigen::Vector2d undistort(const Eigen::Vector2d& distorted) const;

  // Camera-frame point -> pixel; nullopt behind the camera.
  std::optional<Eigen::Vector2d> projectCamera(const Eigen::Vector3d& pointCamera) const;
  // World point -> pixel; nullopt behind the camera.
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& pointWorld) const;
  // Pixel -> unit ray direction in the camera frame (through the distortion model).
  Eigen::Vector3d rayCamera(const Eigen::Vector2d& pixel) const;
  // Pixel -> unit ray direction in the world frame; origin is the camera centre.
  Eigen::Vector3d rayWorld(const Eigen::Vector2d& pixel) const;
  Eigen::Vector3d centreWorld() const { return worldFromCamera.translation(); }
};

}  // namespace station
