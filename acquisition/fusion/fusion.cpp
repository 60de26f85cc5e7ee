#include "acquisition/fusion/fusion.h"

#include <chrono>
#include <cmath>
#include <string>

#include "acquisition/fusion/depth_filter.h"
#include "acquisition/fusion/marching_cubes.h"
#include "acquisition/fusion/mesh_cleanup.h"
#include "acquisition/fusion/tsdf_volume.h"
#include "core/log.h"
#include "core/parallel.h"

namespace station::acquisition {
namespace {

// Checks one view before anything is allocated; the message names the view.
Status validateView(const DepthView& view, std::size_t index) {
  const std::string name = "fusion: view " + std::to_string(index) + " ('" + view.deviceId + "')";
  if (view.depth == nullptr) {
    return Error(ErrorCode::kInvalidArgument,
                 name + " has no depth image; pass a pointer to its frame's depth");
  }
  if (view.depth->channels() != 1 && !view.depth->empty()) {
    return Error(ErrorCode::kInvalidArgument, name + ": depth image must have one channel, it has " +
                                                  std::to_string(view.depth->channels()));
  }
  const CameraModel& cam = view.calibration.camera;
  if (Status s = cam.validate(); !s) return s.error().withContext(name + " calibration");
  if (cam.width != view.depth->width() || cam.height != view.depth->height()) {
    return Error(ErrorCode::kInvalidArgument,
                 name + ": depth image is " + std::to_string(view.depth->width()) + "x" +
                     std::to_string(view.depth->height()) + " but its calibration is for " +
                     std::to_string(cam.width) + "x" + std::to_string(cam.height) +
                     "; pass the calibration of the mode the frame was taken in");
  }
  const double scale = view.calibration.depthScaleMetres;
  if (!(scale > 0.0) || !std::isfinite(scale) || scale > 1.0) {
    return Error(ErrorCode::kInvalidArgument,
                 name + ": depthScaleMetres must be in (0, 1] metres per unit, got " + std::to_string(scale));
  }
  if (!cam.worldFromCamera.matrix().allFinite()) {
    return Error(ErrorCode::kInvalidArgument, name + ": worldFromCamera is not finite");
  }
  return ok();
}

}  // namespace

Result<Scan> fuseRange(std::span<const DepthView> views, const FusionOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  STATION_TRY(validateFusionOptions(options));
  if (views.empty()) {
    return Error(ErrorCode::kInvalidArgument,
                 "fusion: no depth views given; capture at least one range frame");
  }
  for (std::size_t i = 0; i < views.size(); ++i)
    STATION_TRY(validateView(views[i], i));

  std::vector<detail::FilteredView> filtered(views.size());
  // Views in parallel would double the memory peak of the row-parallel filter; rows are parallel inside.
  for (std::size_t i = 0; i < views.size(); ++i)
    filtered[i] = detail::filterView(views[i], options);
  Scan scan;
  const auto since = [](std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
  };
  scan.stats.filterSeconds = since(start);
  auto stage = std::chrono::steady_clock::now();
  scan.stats.views = views.size();
  std::size_t imageBytes = 0;
  for (const auto& f : filtered) {
    scan.stats.validPixels += f.validPixels;
    scan.stats.keptPixels += f.keptPixels;
    imageBytes +=
        f.pixels.capacity() * sizeof(detail::FilteredPixel) + f.normalised.capacity() * sizeof(Vec2f);
  }
  if (scan.stats.validPixels == 0) {
    return Error(ErrorCode::kInvalidArgument,
                 "fusion: none of the " + std::to_string(views.size()) +
                     " depth views has a valid pixel (all depth 0); check the heads' range and exposure");
  }
  if (scan.stats.keptPixels == 0) {
    return Error(ErrorCode::kFailedPrecondition,
                 "fusion: every depth pixel was rejected as noise or grazing (fusion.min_support, "
                 "fusion.min_cos_incidence); check the frames");
  }

  detail::TsdfVolume volume(options.voxelSize);
  STATION_TRY(volume.allocate(filtered, options));
  volume.integrate(filtered, options);
  scan.stats.integrateSeconds = since(stage);
  stage = std::chrono::steady_clock::now();
  scan.stats.blocks = volume.blockCount();
  scan.stats.voxels = volume.blockCount() * detail::TsdfVolume::kBlockVoxels;
  scan.stats.bytes = volume.bytes() + imageBytes;

  detail::ExtractedSurface surface = detail::extractSurface(volume, options);
  filtered.clear();
  scan.stats.extractSeconds = since(stage);
  stage = std::chrono::steady_clock::now();
  const detail::CleanupCounts counts = detail::cleanSurface(surface, options);
  scan.stats.floorTrianglesRemoved = counts.floorTriangles;
  scan.stats.componentsRemoved = counts.components;
  scan.stats.trianglesRemoved = counts.componentTriangles;
  if (surface.mesh.triangles.empty()) {
    return Error(ErrorCode::kFailedPrecondition,
                 "fusion: no surface was observed by the views (" + std::to_string(scan.stats.keptPixels) +
                     " pixels kept, " + std::to_string(scan.stats.blocks) +
                     " blocks); check that the heads overlap and fusion.min_weight");
  }
  scan.mesh = std::move(surface.mesh);
  scan.mesh.normals = computeVertexNormals(scan.mesh);
  scan.confidence.resize(scan.mesh.vertexCount());
  for (std::size_t v = 0; v < scan.confidence.size(); ++v) {
    scan.confidence[v] = static_cast<float>(1.0 - std::exp(-static_cast<double>(surface.sumCos[v])));
  }
  scan.viewCount = std::move(surface.viewCount);
  scan.stats.cleanupSeconds = since(stage);
  scan.stats.seconds = since(start);
  logger("fusion")->info(
      "fused {} views: {} of {} pixels kept, {} blocks ({:.1f} MiB), {} vertices, {} triangles, {} floating "
      "components ({} triangles) and {} floor triangles removed, {:.3f} s (filter {:.3f}, integrate {:.3f}, "
      "extract {:.3f}, clean-up {:.3f})",
      scan.stats.views, scan.stats.keptPixels, scan.stats.validPixels, scan.stats.blocks,
      static_cast<double>(scan.stats.bytes) / (1024.0 * 1024.0), scan.mesh.vertexCount(),
      scan.mesh.triangleCount(), scan.stats.componentsRemoved, scan.stats.trianglesRemoved,
      scan.stats.floorTrianglesRemoved, scan.stats.seconds, scan.stats.filterSeconds,
      scan.stats.integrateSeconds, scan.stats.extractSeconds, scan.stats.cleanupSeconds);
  return scan;
}

}  // namespace station::acquisition
