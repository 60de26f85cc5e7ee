#include "acquisition/fusion/depth_filter.h"

#include <algorithm>
#include <cmath>

#include "core/parallel.h"

namespace station::acquisition::detail {
namespace {

// Slope a neighbour may have against the centre before it counts as an outlier (tan 60 degrees).
constexpr double kSlopeAllowance = 1.7320508;

}  // namespace

long FilteredView::pixelOf(const Eigen::Vector3d& cam) const {
  if (cam.z() <= 1e-6) return -1;
  double xn = cam.x() / cam.z();
  double yn = cam.y() / cam.z();
  if (distorted) {
    const Eigen::Vector2d d = camera.distort(Eigen::Vector2d(xn, yn));
    xn = d.x();
    yn = d.y();
  }
  const double u = fx * xn + cx;
  const double v = fy * yn + cy;
  if (!(u >= 0.0 && v >= 0.0 && u < width && v < height)) return -1;
  return static_cast<long>(v) * width + static_cast<long>(u);
}

Eigen::Vector2d FilteredView::normalisedOf(int x, int y) const {
  if (distorted) return normalised[static_cast<std::size_t>(y) * width + x].cast<double>();
  return {(x + 0.5 - cx) / fx, (y + 0.5 - cy) / fy};
}

FilteredView filterView(const DepthView& view, const FusionOptions& o) {
  FilteredView f;
  const CameraModel& cam = view.calibration.camera;
  const DepthImage& depth = *view.depth;
  f.width = depth.width();
  f.height = depth.height();
  f.fx = cam.fx;
  f.fy = cam.fy;
  f.cx = cam.cx;
  f.cy = cam.cy;
  f.distorted = cam.hasDistortion();
  f.camera = cam;
  const Eigen::Isometry3d cameraFromWorld = cam.worldFromCamera.inverse();
  f.cameraFromWorldR = cameraFromWorld.linear();
  f.cameraFromWorldT = cameraFromWorld.translation();
  f.centreWorld = cam.worldFromCamera.translation();
  const std::size_t count = static_cast<std::size_t>(f.width) * f.height;
  f.pixels.assign(count, FilteredPixel{});
  if (f.distorted) {
    f.normalised.resize(count);
    parallelFor(static_cast<std::size_t>(f.height), 16, [&](std::size_t y0, std::size_t y1) {
      for (std::size_t y = y0; y < y1; ++y) {
        for (int x = 0; x < f.width; ++x) {
          const Eigen::Vector2d d((x + 0.5 - cam.cx) / cam.fx,
                                  (static_cast<double>(y) + 0.5 - cam.cy) / cam.fy);
          f.normalised[y * f.width + x] = cam.undistort(d).cast<float>();
        }
      }
    });
  }

  const double scale = view.calibration.depthScaleMetres;
  const int r = std::max(1, o.smoothRadiusPx);
  const double windowArea = static_cast<double>((2 * r + 1) * (2 * r + 1));
  const double sigmaRef = depthSigma(o, 1.0);
  std::vector<std::size_t> validPerRow(static_cast<std::size_t>(f.height), 0);
  std::vector<std::size_t> keptPerRow(static_cast<std::size_t>(f.height), 0);

  parallelFor(static_cast<std::size_t>(f.height), 8, [&](std::size_t row0, std::size_t row1) {
    std::vector<std::uint16_t> window;
    window.reserve(static_cast<std::size_t>(windowArea));
    for (std::size_t row = row0; row < row1; ++row) {
      const int y = static_cast<int>(row);
      for (int x = 0; x < f.width; ++x) {
        const std::uint16_t raw = depth.at(x, y);
        double dc = raw * scale;
        bool filled = false;
        if (raw == 0) {
          // A dropout inside a well-supported window is interpolated (never extrapolated past an edge).
          if (o.fillSupport >= 1.0) continue;
          window.clear();
          bool left = false, right = false, up = false, down = false;
          for (int dv = -r; dv <= r; ++dv) {
            const int yy = y + dv;
            if (yy < 0 || yy >= f.height) continue;
            const std::uint16_t* rowPtr = depth.row(yy);
            for (int du = -r; du <= r; ++du) {
              const int xx = x + du;
              if (xx < 0 || xx >= f.width || rowPtr[xx] == 0) continue;
              window.push_back(rowPtr[xx]);
              left |= du < 0;
              right |= du > 0;
              up |= dv < 0;
              down |= dv > 0;
            }
          }
          if (!(left && right && up && down) ||
              static_cast<double>(window.size()) < o.fillSupport * windowArea)
            continue;
          std::nth_element(window.begin(), window.begin() + window.size() / 2, window.end());
          dc = window[window.size() / 2] * scale;
          filled = true;
        } else {
          ++validPerRow[row];
        }
        const double footprint = dc / cam.fx;
        const double tauBase = o.smoothJumpSigmas * depthSigma(o, dc);
        // Robust plane fit dz = a + b du + c dv over the agreeing neighbours (relative to the centre).
        double n = 0, su = 0, sv = 0, suu = 0, svv = 0, suv = 0, sd = 0, sdu = 0, sdv = 0;
        bool edge = false;
        for (int dv = -r; dv <= r; ++dv) {
          const int yy = y + dv;
          if (yy < 0 || yy >= f.height) {
            edge = true;
            continue;
          }
          const std::uint16_t* rowPtr = depth.row(yy);
          for (int du = -r; du <= r; ++du) {
            const int xx = x + du;
            if (xx < 0 || xx >= f.width) {
              edge = true;
              continue;
            }
            const std::uint16_t rn = rowPtr[xx];
            if (rn == 0) {
              edge = true;
              continue;
            }
            const double dd = rn * scale - dc;
            if (std::abs(dd) > o.edgeJumpMetres) edge = true;
            const double tau = tauBase + kSlopeAllowance * footprint * std::max(std::abs(du), std::abs(dv));
            if (std::abs(dd) > tau) continue;
            n += 1;
            su += du;
            sv += dv;
            suu += du * du;
            svv += dv * dv;
            suv += du * dv;
            sd += dd;
            sdu += dd * du;
            sdv += dd * dv;
          }
        }
        const double support = n / windowArea;
        if (support < (filled ? o.fillSupport : o.minSupport) || n < 4) continue;
        Eigen::Matrix3d a;
        a << n, su, sv, su, suu, suv, sv, suv, svv;
        const Eigen::Vector3d b(sd, sdu, sdv);
        Eigen::Vector3d p = Eigen::Vector3d::Zero();
        const double det = a.determinant();
        if (std::abs(det) > 1e-9) p = a.inverse() * b;
        const double z = o.smoothRadiusPx > 0 ? dc + p.x() : dc;
        if (!(z > 0)) continue;
        const Eigen::Vector2d xy = f.normalisedOf(x, y);
        const Eigen::Vector3d ray(xy.x(), xy.y(), 1.0);
        const Eigen::Vector3d pu = p.y() * ray + Eigen::Vector3d(z / cam.fx, 0, 0);
        const Eigen::Vector3d pv = p.z() * ray + Eigen::Vector3d(0, z / cam.fy, 0);
        const Eigen::Vector3d normal = pu.cross(pv);
        const double nn = normal.norm();
        if (nn <= 0) continue;
        const double cosI = std::abs(normal.dot(ray)) / (nn * ray.norm());
        if (cosI < o.minCosIncidence) continue;
        const double rel = sigmaRef / depthSigma(o, z);
        FilteredPixel& out = f.pixels[row * f.width + x];
        out.depth = static_cast<float>(z);
        out.cosIncidence = static_cast<float>(cosI);
        out.weight = static_cast<float>(cosI * support * rel * rel);
        out.edge = edge || filled ? 1 : 0;
        ++keptPerRow[row];
      }
    }
  });
  for (std::size_t y = 0; y < validPerRow.size(); ++y) {
    f.validPixels += validPerRow[y];
    f.keptPixels += keptPerRow[y];
  }
  return f;
}

}  // namespace station::acquisition::detail
