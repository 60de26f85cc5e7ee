#include "core/camera.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace station {

CameraModel CameraModel::fromFov(int width, int height, double horizontalFovDeg) {
  CameraModel c;
  c.width = width;
  c.height = height;
  c.fx = c.fy = 0.5 * width / std::tan(0.5 * horizontalFovDeg * std::numbers::pi / 180.0);
  c.cx = 0.5 * width;
  c.cy = 0.5 * height;
  return c;
}

CameraModel CameraModel::scaled(double factor) const {
  CameraModel c = *this;
  c.width = std::max(1, static_cast<int>(std::lround(width * factor)));
  c.height = std::max(1, static_cast<int>(std::lround(height * factor)));
  const double sx = static_cast<double>(c.width) / width, sy = static_cast<double>(c.height) / height;
  c.fx *= sx;
  c.cx *= sx;
  c.fy *= sy;
  c.cy *= sy;
  return c;
}

void CameraModel::lookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                         const Eigen::Vector3d& up) {
  const Eigen::Vector3d z = (target - eye).normalized();
  Eigen::Vector3d x = z.cross(up);
  if (x.squaredNorm() < 1e-12) x = z.unitOrthogonal();
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);  // image down
  Eigen::Matrix3d r;
  r.col(0) = x;
  r.col(1) = y;
  r.col(2) = z;
  worldFromCamera.setIdentity();
  worldFromCamera.linear() = r;
  worldFromCamera.translation() = eye;
}

Status CameraModel::validate() const {
  auto finite = [](double v) { return std::isfinite(v); };
  if (width <= 0 || height <= 0 || width > 20000 || height > 20000) {
    return Error(ErrorCode::kInvalidArgument, "camera size " + std::to_string(width) + "x" +
                                                  std::to_string(height) + " is outside 1..20000 pixels");
  }
  if (!(fx > 0) || !(fy > 0) || !finite(fx) || !finite(fy) || !finite(cx) || !finite(cy)) {
    return Error(ErrorCode::kInvalidArgument, "camera focal lengths must be positive and finite");
  }
  if (!finite(k1) || !finite(k2) || !finite(p1) || !finite(p2) || !finite(k3)) {
    return Error(ErrorCode::kInvalidArgument, "camera distortion coefficients must be finite");
  }
  return ok();
}

Eigen::Vector2d CameraModel::distort(const Eigen::Vector2d& n) const {
  const double x = n.x(), y = n.y();
  const double r2 = x * x + y * y;
  const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
  return {x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x),
          y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y};
}

Eigen::Vector2d CameraModel::undistort(const Eigen::Vector2d& d) const {
  if (!hasDistortion()) return d;
  Eigen::Vector2d n = d;
  for (int i = 0; i < 20; ++i) {
    const double x = n.x(), y = n.y();
    const double r2 = x * x + y * y;
    const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const double dx = 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
    const double dy = p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
    n = Eigen::Vector2d((d.x() - dx) / radial, (d.y() - dy) / radial);
  }
  return n;
}

std::optional<Eigen::Vector2d> CameraModel::projectCamera(const Eigen::Vector3d& p) const {
  if (p.z() <= 0) return std::nullopt;
  const Eigen::Vector2d d = distort(Eigen::Vector2d(p.x() / p.z(), p.y() / p.z()));
  return Eigen::Vector2d(fx * d.x() + cx, fy * d.y() + cy);
}

std::optional<Eigen::Vector2d> CameraModel::project(const Eigen::Vector3d& pointWorld) const {
  return projectCamera(worldFromCamera.inverse() * pointWorld);
}

Eigen::Vector3d CameraModel::rayCamera(const Eigen::Vector2d& pixel) const {
  const Eigen::Vector2d d((pixel.x() - cx) / fx, (pixel.y() - cy) / fy);
  const Eigen::Vector2d n = undistort(d);
  return Eigen::Vector3d(n.x(), n.y(), 1.0).normalized();
}

Eigen::Vector3d CameraModel::rayWorld(const Eigen::Vector2d& pixel) const {
  return worldFromCamera.linear() * rayCamera(pixel);
}

}  // namespace station
