#include "core/camera.h"

#include <gtest/gtest.h>

#include <cmath>

namespace station {
namespace {

TEST(Camera, ProjectAndBackProjectRoundTrip) {
  CameraModel cam = CameraModel::fromFov(640, 480, 60.0);
  cam.k1 = -0.12;
  cam.k2 = 0.03;
  cam.p1 = 0.001;
  cam.p2 = -0.0005;
  cam.lookAt(Eigen::Vector3d(0, 1, 3), Eigen::Vector3d(0, 1, 0));
  ASSERT_TRUE(cam.validate());
  for (double x : {-0.5, 0.0, 0.4}) {
    for (double y : {0.2, 1.0, 1.6}) {
      const Eigen::Vector3d p(x, y, 0.1);
      auto pixel = cam.project(p);
      ASSERT_TRUE(pixel);
      const Eigen::Vector3d ray = cam.rayWorld(*pixel);
      const Eigen::Vector3d toPoint = (p - cam.centreWorld()).normalized();
      EXPECT_NEAR(ray.dot(toPoint), 1.0, 1e-9) << x << " " << y;
    }
  }
}

// A camera at half resolution sees every point at half the pixel coordinates.
TEST(Camera, ScaledCameraProjectsToScaledPixels) {
  CameraModel cam = CameraModel::fromFov(1280, 960, 40.0);
  cam.k1 = -0.05;
  cam.lookAt(Eigen::Vector3d(0, 1, 3), Eigen::Vector3d(0, 1, 0));
  const CameraModel half = cam.scaled(0.5);
  EXPECT_EQ(half.width, 640);
  EXPECT_EQ(half.height, 480);
  ASSERT_TRUE(half.validate());
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(0.3, 1.6, 0.1), Eigen::Vector3d(-0.4, 0.2, -0.2)}) {
    const auto a = cam.project(p), b = half.project(p);
    ASSERT_TRUE(a && b);
    EXPECT_NEAR(b->x(), 0.5 * a->x(), 1e-9);
    EXPECT_NEAR(b->y(), 0.5 * a->y(), 1e-9);
  }
  EXPECT_EQ(cam.scaled(1e-6).width, 1);  // never an empty image
}

TEST(Camera, LookAtConventions) {
  CameraModel cam = CameraModel::fromFov(100, 100, 90.0);
  cam.lookAt(Eigen::Vector3d(0, 1, 5), Eigen::Vector3d(0, 1, 0));
  // The target projects to the principal point; a point above it is higher in the image (smaller v).
  auto centre = cam.project(Eigen::Vector3d(0, 1, 0));
  ASSERT_TRUE(centre);
  EXPECT_NEAR(centre->x(), 50.0, 1e-9);
  EXPECT_NEAR(centre->y(), 50.0, 1e-9);
  auto above = cam.project(Eigen::Vector3d(0, 2, 0));
  ASSERT_TRUE(above);
  EXPECT_LT(above->y(), 50.0);
  // Seen from the front (+Z), the visitor's left (+X) appears on the image's right.
  auto left = cam.project(Eigen::Vector3d(1, 1, 0));
  ASSERT_TRUE(left);
  EXPECT_GT(left->x(), 50.0);
  EXPECT_FALSE(cam.project(Eigen::Vector3d(0, 1, 10)));  // behind the camera
}

TEST(Camera, ValidateRejectsNonsense) {
  CameraModel cam;
  EXPECT_FALSE(cam.validate());
  cam = CameraModel::fromFov(10, 10, 50);
  cam.k1 = std::nan("");
  EXPECT_FALSE(cam.validate());
}

}  // namespace
}  // namespace station
