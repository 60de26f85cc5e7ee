// The fuse stage: the stored depth frames of every working range head fused into scan.ply, or a
// third-party scan file imported instead (scan_import.path); a photo-only booth has no scan.
#include <system_error>

#include "acquisition/fusion/fusion.h"
#include "acquisition/import/scan_import.h"
#include "acquisition/store/raw_store.h"
#include "core/meshio/mesh_io.h"
#include "station/pipeline.h"
#include "station/scoring.h"

namespace station {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json scanSummary(const acquisition::Scan& scan) {
  double confidence = 0;
  for (float c : scan.confidence)
    confidence += c;
  return {{"vertices", scan.mesh.vertexCount()},
          {"triangles", scan.mesh.triangleCount()},
          {"mean_confidence", scan.confidence.empty() ? 0.0 : confidence / scan.confidence.size()}};
}

// Scan against the truth (simulated sessions): accuracy where observed and completeness of the truth.
Result<json> truthScore(const StageContext& context, const acquisition::Scan& scan) {
  const fs::path reference = context.layout.truth() / "reference.ply";
  if (!fs::exists(reference)) return json();
  STATION_ASSIGN_OR_RETURN(const Mesh truth, readMesh(reference));
  STATION_ASSIGN_OR_RETURN(const SurfaceDistances accuracy, surfaceDistances(scan.mesh, truth, 0.003));
  STATION_ASSIGN_OR_RETURN(const SurfaceDistances completeness, surfaceDistances(truth, scan.mesh, 0.005));
  return json{{"scan_to_truth", accuracy.toJson(0.003)}, {"truth_to_scan", completeness.toJson(0.005)}};
}

}  // namespace

Result<json> runFuseStage(const StageContext& context) {
  const Config& config = context.config.config;
  json summary;
  acquisition::Scan scan;
  const std::string importPath = config.getString("scan_import.path");
  if (!importPath.empty()) {
    fs::path path(importPath);
    if (path.is_relative()) path = context.config.baseDir / path;
    STATION_ASSIGN_OR_RETURN(const acquisition::ImportOptions options,
                             acquisition::importOptionsFromConfig(config));
    context.note("fuse", "importing " + path.string());
    STATION_ASSIGN_OR_RETURN(scan, acquisition::importScan(path, options));
    summary["source"] = "import";
    summary["file"] = path.string();
  } else {
    STATION_ASSIGN_OR_RETURN(const std::vector<acquisition::RawDevice> devices,
                             acquisition::loadRawCapture(context.layout.raw()));
    std::vector<DepthImage> images;
    std::vector<acquisition::DepthView> views;
    std::size_t heads = 0;
    for (const acquisition::RawDevice& d : devices) {
      if (d.info.kind != DeviceKind::kRange || d.failed) continue;
      ++heads;
      for (const acquisition::RawFrameEntry& f : d.frames) {
        STATION_ASSIGN_OR_RETURN(DepthImage depth, acquisition::readRawDepth(d, f));
        images.push_back(std::move(depth));
        views.push_back({d.info.id, nullptr, d.calibration});
      }
    }
    if (views.empty()) {
      context.note("fuse", "no range heads: a photo-only session (the avatar keeps the photo-cloned shape)");
      std::error_code ec;
      fs::remove(context.layout.scan(), ec);
      return json{{"source", "none"}, {"message", "photo-only session, no scan"}};
    }
    for (std::size_t i = 0; i < views.size(); ++i)
      views[i].depth = &images[i];
    STATION_ASSIGN_OR_RETURN(const acquisition::FusionOptions options,
                             acquisition::fusionOptionsFromConfig(config));
    context.progress.event({"progress", "fuse", "", 0, 1, std::to_string(views.size()) + " depth frames"});
    STATION_ASSIGN_OR_RETURN(scan, acquisition::fuseRange(views, options));
    summary["source"] = "fusion";
    summary["heads"] = heads;
    summary["frames"] = views.size();
    summary["voxel_size_mm"] = options.voxelSize * 1000;
    summary["volume_bytes"] = scan.stats.bytes;
    summary["components_removed"] = scan.stats.componentsRemoved;
  }
  STATION_TRY(acquisition::writeScan(context.layout.scan(), scan));
  summary["scan"] = scanSummary(scan);
  STATION_ASSIGN_OR_RETURN(const json truth, truthScore(context, scan));
  if (!truth.is_null()) summary["truth"] = truth;
  summary["message"] = "scan.ply: " + std::to_string(scan.mesh.vertexCount()) + " vertices";
  return summary;
}

}  // namespace station
