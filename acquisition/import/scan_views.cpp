#include "acquisition/import/scan_views.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <numbers>

#include "core/raycast/ray_caster.h"
#include "core/render/render.h"

namespace station::acquisition {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr double kBelowFloorMetres = 0.10;    // body views show this much below the lowest point
constexpr double kAboveHeadMetres = 0.05;     // and this much above the highest
constexpr double kFaceSpanMetres = 0.36;      // the face views' vertical field at their distance
constexpr double kFaceBelowTopMetres = 0.13;  // face views aim this far below the top of the head
constexpr double kHeadDepthMetres = 0.25;     // the head: the scan's points this far below its top

// A camera at azimuth `azimuthDeg` about +Y (0 = in front, +Z; 90 = the visitor's left, +X) at `distance`
// from `aim`, level with it, whose vertical field of view spans `span` metres at the aim.
CameraModel viewCamera(const ScanViewOptions& o, double azimuthDeg, double distance, double span,
                       const Vec3& aim) {
  const double verticalFov = 2.0 * std::atan(0.5 * span / distance);
  const double aspect = static_cast<double>(o.width) / o.height;
  const double horizontalFovDeg = 2.0 * std::atan(std::tan(0.5 * verticalFov) * aspect) / kDegToRad;
  CameraModel camera = CameraModel::fromFov(o.width, o.height, horizontalFovDeg);
  const double a = azimuthDeg * kDegToRad;
  camera.lookAt(aim + distance * Vec3(std::sin(a), 0.0, std::cos(a)), aim);
  return camera;
}

// The backdrop: options.backdrop unless the scan's own colours come close to it (a blue shirt on the blue
// backdrop would leave a hole in the silhouette); then the candidate the fewest of its vertices come close
// to.
Rgb8 backdropFor(const Mesh& scan, const ScanViewOptions& options) {
  if (!scan.hasColours()) return options.backdrop;
  constexpr int kClose =
      60;  // largest channel difference that counts as close (photo-cloning's threshold: 28)
  const std::array<Rgb8, 5> candidates = {options.backdrop, Rgb8(40, 200, 60), Rgb8(220, 40, 220),
                                          Rgb8(15, 15, 15), Rgb8(245, 245, 245)};
  Rgb8 best = options.backdrop;
  std::size_t fewest = std::numeric_limits<std::size_t>::max();
  for (const Rgb8& c : candidates) {
    std::size_t close = 0;
    for (const Rgb8& colour : scan.colours) {
      int largest = 0;
      for (int i = 0; i < 3; ++i)
        largest = std::max(largest, std::abs(int(colour[i]) - int(c[i])));
      close += largest < kClose ? 1 : 0;
    }
    if (close < fewest) {
      fewest = close;
      best = c;
    }
  }
  return best;
}

}  // namespace

Result<std::vector<ScanView>> renderScanViews(const Mesh& scan, const ScanViewOptions& options) {
  if (scan.positions.empty() || scan.triangles.empty())
    return Error(ErrorCode::kInvalidArgument, "views of the scan: the scan is empty (no triangles)");
  if (options.width <= 0 || options.height <= 0 || !(options.bodyDistanceMetres > 0) ||
      !(options.faceDistanceMetres > 0)) {
    return Error(ErrorCode::kInvalidArgument,
                 "views of the scan: image size and camera distances must be positive");
  }
  const Eigen::AlignedBox3d box = boundingBox(scan);
  const double height = box.max().y() - box.min().y();
  if (!(height > 0.5 && height < 3.0)) {
    return Error(ErrorCode::kInvalidArgument,
                 "views of the scan: the scan is " + std::to_string(height) +
                     " m tall, not a standing person in metres (is it placed in the H-Anim frame?)");
  }
  STATION_ASSIGN_OR_RETURN(const RayCaster caster, RayCaster::build(scan));

  RenderOptions shading;  // flat: every pixel of the scan is its albedo, so the silhouette is the contrast
  shading.backdrop = backdropFor(scan, options);
  shading.defaultColour = options.defaultColour;
  shading.ambient = 1.0;
  shading.diffuse = 0.0;
  shading.headlight = false;

  struct Placement {
    const char* name;
    double azimuthDeg;
    bool face;
  };
  std::vector<Placement> placements = {
      {"front", 0, false}, {"left", 90, false}, {"right", -90, false}, {"back", 180, false}};
  if (options.faceViews) {
    placements.push_back({"face_front", 0, true});
    placements.push_back({"face_side", 90, true});
  }
  // The body views aim at the middle of the scan's extent; the face views at the head's middle in x and z.
  const double span = height + kBelowFloorMetres + kAboveHeadMetres;
  const Vec3 bodyAim(box.center().x(), box.max().y() + kAboveHeadMetres - 0.5 * span, box.center().z());
  Eigen::AlignedBox3d head;
  for (const Vec3& p : scan.positions)
    if (p.y() > box.max().y() - kHeadDepthMetres) head.extend(p);
  const Vec3 faceAim(head.center().x(), box.max().y() - kFaceBelowTopMetres, head.center().z());

  std::vector<ScanView> views;
  for (const Placement& p : placements) {
    ScanView v;
    v.name = p.name;
    v.camera = p.face
                   ? viewCamera(options, p.azimuthDeg, options.faceDistanceMetres, kFaceSpanMetres, faceAim)
                   : viewCamera(options, p.azimuthDeg, options.bodyDistanceMetres, span, bodyAim);
    STATION_ASSIGN_OR_RETURN(v.image, renderRgb(scan, caster, v.camera, shading));
    v.plate = ImageRgb8(options.width, options.height, 3);
    for (int y = 0; y < options.height; ++y) {
      for (int x = 0; x < options.width; ++x) {
        v.plate.at(x, y, 0) = shading.backdrop.x();
        v.plate.at(x, y, 1) = shading.backdrop.y();
        v.plate.at(x, y, 2) = shading.backdrop.z();
      }
    }
    views.push_back(std::move(v));
  }
  return views;
}

}  // namespace station::acquisition
