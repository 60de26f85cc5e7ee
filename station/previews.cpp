#include "station/previews.h"

#include <algorithm>
#include <cmath>

#include "core/raycast/ray_caster.h"
#include "core/render/render.h"

namespace station {

PreviewOptions turntableView(double angleDeg, int tileWidth, int tileHeight, double fovDeg) {
  PreviewOptions preview;
  preview.viewAnglesDeg = {angleDeg};
  preview.tileWidth = tileWidth;
  preview.tileHeight = tileHeight;
  preview.fovDeg = fovDeg;
  preview.render.lightDirection =
      Eigen::AngleAxisd(angleDeg * M_PI / 180.0, Eigen::Vector3d::UnitY()) * Eigen::Vector3d(0.3, 0.6, 0.75);
  return preview;
}

Result<ImageRgb8> turntableStrip(const Mesh& mesh, int tileWidth, int tileHeight, const ImageRgb8* texture) {
  STATION_ASSIGN_OR_RETURN(const RayCaster caster, RayCaster::build(mesh));
  std::vector<ImageRgb8> tiles;
  for (double angle : {0.0, 90.0, 180.0}) {
    PreviewOptions preview = turntableView(angle, tileWidth, tileHeight, 20.0);
    preview.render.texture = mesh.hasUvs() ? texture : nullptr;
    STATION_ASSIGN_OR_RETURN(ImageRgb8 tile, renderPreview(mesh, caster, preview));
    tiles.push_back(std::move(tile));
  }
  return sideBySide({&tiles[0], &tiles[1], &tiles[2]});
}

Result<ImageRgb8> besidePhoto(const Mesh& mesh, const CameraModel& camera, const ImageRgb8& photo,
                              const ImageRgb8& plate, const ImageRgb8* texture, double scale) {
  STATION_ASSIGN_OR_RETURN(const RayCaster caster, RayCaster::build(mesh));
  const CameraModel view = scale == 1.0 ? camera : camera.scaled(scale);
  const bool platesFit = plate.width() == camera.width && plate.height() == camera.height;
  const ImageRgb8 smallPlate =
      platesFit && scale != 1.0 ? resizeImage(plate, view.width, view.height) : plate;
  const ImageRgb8 smallPhoto = scale != 1.0 ? resizeImage(photo, view.width, view.height) : photo;
  RenderOptions options;
  options.backgroundPlate = platesFit ? &smallPlate : nullptr;
  options.texture = mesh.hasUvs() ? texture : nullptr;
  STATION_ASSIGN_OR_RETURN(const ImageRgb8 render, renderRgb(mesh, caster, view, options));
  return sideBySide({&smallPhoto, &render});
}

namespace {

Rgb8 heat(double t) {
  t = std::clamp(t, 0.0, 1.0);
  // blue -> cyan -> green -> yellow -> red
  const double r = std::clamp(4.0 * t - 2.0, 0.0, 1.0);
  const double g = t < 0.75 ? std::clamp(4.0 * t, 0.0, 1.0) : std::clamp(4.0 - 4.0 * t, 0.0, 1.0);
  const double b = std::clamp(2.0 - 4.0 * t, 0.0, 1.0);
  return Rgb8(static_cast<std::uint8_t>(255 * r), static_cast<std::uint8_t>(255 * g),
              static_cast<std::uint8_t>(255 * b));
}

}  // namespace

std::vector<Rgb8> heatColours(const std::vector<float>& distances, double fullScale) {
  std::vector<Rgb8> out(distances.size());
  for (std::size_t i = 0; i < distances.size(); ++i)
    out[i] = std::isfinite(distances[i]) ? heat(std::abs(distances[i]) / fullScale) : Rgb8(150, 150, 150);
  return out;
}

ImageRgb8 heatLegend(int width, int height) {
  ImageRgb8 legend(width, height, 3);
  for (int x = 0; x < width; ++x) {
    const Rgb8 c = heat(double(x) / std::max(1, width - 1));
    for (int y = 0; y < height; ++y)
      for (int k = 0; k < 3; ++k)
        legend.at(x, y, k) = c[k];
  }
  return legend;
}

void drawMarkers(ImageRgb8& image, const std::vector<Eigen::Vector2d>& pixels, const Rgb8& colour,
                 int radius) {
  for (const Eigen::Vector2d& p : pixels) {
    const int cx = static_cast<int>(std::floor(p.x())), cy = static_cast<int>(std::floor(p.y()));
    for (int dy = -radius; dy <= radius; ++dy) {
      for (int dx = -radius; dx <= radius; ++dx) {
        const int x = cx + dx, y = cy + dy;
        if (x < 0 || y < 0 || x >= image.width() || y >= image.height()) continue;
        const double r = std::sqrt(double(dx * dx + dy * dy));
        if (r > radius || (r < radius - 1.5 && r > 1.5)) continue;  // ring + dot
        for (int k = 0; k < 3; ++k)
          image.at(x, y, k) = colour[k];
      }
    }
  }
}

ImageRgb8 sideBySide(const std::vector<const ImageRgb8*>& images) {
  int width = 0, height = 0;
  for (const ImageRgb8* i : images) {
    width += i->width();
    height = std::max(height, i->height());
  }
  ImageRgb8 out(std::max(1, width), std::max(1, height), 3, 255);
  int x0 = 0;
  for (const ImageRgb8* i : images) {
    for (int y = 0; y < i->height(); ++y)
      for (int x = 0; x < i->width(); ++x)
        for (int k = 0; k < 3; ++k)
          out.at(x0 + x, y, k) = i->channels() == 3 ? i->at(x, y, k) : i->at(x, y, 0);
    x0 += i->width();
  }
  return out;
}

}  // namespace station
