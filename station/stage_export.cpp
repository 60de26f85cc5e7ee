// The export stage: the fitted avatar (body/fit.json) in the default pose with its texture and motion as
// .wrl / .x3d / .glb, the capture-pose PLY with provenance colours, preview renders, and the report.
#include <chrono>
#include <cstdio>
#include <system_error>

#include "acquisition/fusion/fusion.h"
#include "acquisition/store/raw_store.h"
#include "core/fs.h"
#include "core/meshio/mesh_io.h"
#include "fitting/animation/skeleton.h"
#include "fitting/avatar/avatar.h"
#include "fitting/avatar/avatar_io.h"
#include "fitting/avatar/motion_check.h"
#include "fitting/export/export.h"
#include "station/motion_source.h"
#include "station/pipeline.h"
#include "station/previews.h"
#include "station/report.h"

namespace station {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Seconds with two decimals.
std::string secondsText(double seconds) {
  char text[32];
  std::snprintf(text, sizeof text, "%.2f", seconds);
  return text;
}

// One vertex per triangle corner with the generic body's per-corner UVs, so a textured render has no
// seams where a vertex sits on the border of two atlas rectangles.
Mesh cornerUvMesh(const Mesh& mesh, const body::GenericBody& generic) {
  Mesh out;
  out.positions.reserve(3 * mesh.triangleCount());
  for (std::size_t t = 0; t < mesh.triangleCount(); ++t) {
    const std::uint32_t base = static_cast<std::uint32_t>(out.positions.size());
    for (int k = 0; k < 3; ++k) {
      out.positions.push_back(mesh.positions[mesh.triangles[t][k]]);
      out.normals.push_back(mesh.normals[mesh.triangles[t][k]]);
      out.uvs.push_back(generic.cornerUvs[3 * t + k]);
    }
    out.triangles.emplace_back(base, base + 1, base + 2);
  }
  return out;
}

// Colours of the provenance debug export: scan green, blended yellow, photo blue, feature magenta.
std::vector<Rgb8> provenanceColours(const avatar::FittedBody& fitted) {
  std::vector<Rgb8> out(fitted.provenance.size());
  for (std::size_t v = 0; v < out.size(); ++v) {
    switch (fitted.provenance[v]) {
      case avatar::Provenance::kScan:
        out[v] = Rgb8(60, 180, 75);
        break;
      case avatar::Provenance::kBlended:
        out[v] = Rgb8(230, 200, 40);
        break;
      case avatar::Provenance::kPhoto:
        out[v] = Rgb8(70, 110, 220);
        break;
      case avatar::Provenance::kFeature:
        out[v] = Rgb8(200, 60, 200);
        break;
      case avatar::Provenance::kGeneric:
        out[v] = Rgb8(160, 160, 160);
        break;
    }
  }
  return out;
}

Status writePreviews(const StageContext& context, const body::GenericBody& generic,
                     const avatar::FittedBody& fitted, const ImageRgb8* texture, json& files) {
  const Config& config = context.config.config;
  const int w = static_cast<int>(config.getInt("report.render_width"));
  const int h = static_cast<int>(config.getInt("report.render_height"));
  const SessionLayout& l = context.layout;
  STATION_ASSIGN_OR_RETURN(Mesh captured, avatar::captureMesh(generic, fitted));
  const Mesh textured = cornerUvMesh(captured, generic);
  STATION_ASSIGN_OR_RETURN(const ImageRgb8 avatarStrip, turntableStrip(textured, w, h, texture));
  STATION_TRY(writePng(l.preview() / "avatar.png", avatarStrip));
  files["preview_avatar"] = "preview/avatar.png";
  Mesh heat = captured;
  heat.uvs.clear();
  heat.colours = heatColours(fitted.scanDistance, 0.010);
  STATION_ASSIGN_OR_RETURN(const ImageRgb8 heatStrip, turntableStrip(heat, w, h));
  STATION_TRY(writePng(l.preview() / "error.png", heatStrip));
  STATION_TRY(writePng(l.preview() / "error_legend.png", heatLegend(w, 16)));
  files["preview_error"] = "preview/error.png";
  Mesh provenance = captured;
  provenance.uvs.clear();
  provenance.colours = provenanceColours(fitted);
  STATION_TRY(writeFileAtomic(l.body() / "avatar_provenance.ply", encodePly(provenance)));
  STATION_ASSIGN_OR_RETURN(const ImageRgb8 provenanceStrip, turntableStrip(provenance, w, h));
  STATION_TRY(writePng(l.preview() / "provenance.png", provenanceStrip));
  files["preview_provenance"] = "preview/provenance.png";
  if (fs::exists(l.scan())) {
    STATION_ASSIGN_OR_RETURN(const acquisition::Scan scan, acquisition::readScan(l.scan()));
    STATION_ASSIGN_OR_RETURN(const ImageRgb8 scanStrip, turntableStrip(scan.mesh, w, h));
    STATION_TRY(writePng(l.preview() / "scan.png", scanStrip));
    files["preview_scan"] = "preview/scan.png";
  }
  if (fs::exists(l.avatarPhoto())) {
    STATION_ASSIGN_OR_RETURN(const Mesh photoMesh, readMesh(l.avatarPhoto()));
    STATION_ASSIGN_OR_RETURN(const ImageRgb8 photoStrip, turntableStrip(photoMesh, w, h));
    STATION_TRY(writePng(l.preview() / "photo_clone.png", photoStrip));
    files["preview_photo_clone"] = "preview/photo_clone.png";
  }
  // The avatar seen by each body camera, beside its photo.
  if (auto devices = acquisition::loadRawCapture(l.raw())) {
    json beside = json::array();
    for (const acquisition::RawDevice& d : *devices) {
      if (d.info.kind != DeviceKind::kPhoto || d.failed) continue;
      const acquisition::RawFrameEntry* plate = d.firstPlate();
      const acquisition::RawFrameEntry* shot = d.lastShot();
      if (!shot || !plate) continue;
      STATION_ASSIGN_OR_RETURN(const ImageRgb8 photo, acquisition::readRawPhoto(d, *shot));
      STATION_ASSIGN_OR_RETURN(const ImageRgb8 plateImage, acquisition::readRawPhoto(d, *plate));
      STATION_ASSIGN_OR_RETURN(const ImageRgb8 pair,
                               besidePhoto(textured, d.calibration.camera, photo, plateImage, texture,
                                           config.getDouble("report.beside_scale")));
      const std::string name = "preview/beside_" + d.info.id + ".png";
      STATION_TRY(writePng(l.dir / name, pair));
      beside.push_back({{"view", d.info.id}, {"file", name}});
    }
    files["beside_photos"] = beside;
  }
  return {};
}

// The motion check for the report; a "warning" when the avatar folds more than `tolerance` triangles in a
// frame.
json motionFoldsJson(const avatar::MotionFolds& folds, const animation::Motion& motion,
                     std::size_t tolerance) {
  json j = {{"motion", motion.name},
            {"frames_checked", folds.framesChecked},
            {"frames_with_folds", folds.framesWithFolds},
            {"total_folded", folds.totalFolded},
            {"worst_folded", folds.worstFolded},
            {"worst_frame", folds.worstFrame},
            {"worst_frame_seconds", static_cast<double>(folds.worstFrame) / motion.fps},
            {"worst_frame_by_segment", folds.worstBySegment},  // std::map: a JSON object, {} when empty
            {"total_by_segment", folds.totalBySegment},
            {"worst_frame_triangles", folds.worstTriangles}};
  if (folds.worstFolded > tolerance) {
    std::string segments;
    for (const auto& [segment, n] : folds.worstBySegment)
      segments += (segments.empty() ? "" : ", ") + segment + " " + std::to_string(n);
    j["warning"] =
        "the avatar folds " + std::to_string(folds.worstFolded) + " triangles the generic body does not at " +
        secondsText(static_cast<double>(folds.worstFrame) / motion.fps) + " s of motion '" + motion.name +
        "' (" + segments + "; " + std::to_string(folds.framesWithFolds) + " of " +
        std::to_string(folds.framesChecked) +
        " frames fold): look at those segments in the viewer; re-fit or re-scan if they look wrong";
  }
  return j;
}

}  // namespace

Result<json> runExportStage(const StageContext& context) {
  const Config& config = context.config.config;
  const SessionLayout& l = context.layout;
  const body::GenericBody& generic = body::buildGenericBody();
  STATION_ASSIGN_OR_RETURN(const avatar::FittedBody fitted, avatar::readFitted(l.fit(), generic));
  std::optional<ImageRgb8> texture;
  if (fs::exists(l.texture())) {
    STATION_ASSIGN_OR_RETURN(texture, readImage8(l.texture()));
  }

  std::string motionSpec = config.getString("export.motion");
  if (motionSpec != "builtin" && fs::path(motionSpec).is_relative())
    motionSpec = (context.config.baseDir / motionSpec).string();
  STATION_ASSIGN_OR_RETURN(
      const animation::Motion motion,
      loadExportMotion(motionSpec, config.getDouble("export.fps"), fitted.restJointCentres));
  json animationCheck = nullptr;
  if (config.getBool("export.check_motion")) {
    const auto checkStart = std::chrono::steady_clock::now();
    STATION_ASSIGN_OR_RETURN(const avatar::MotionFolds folds, avatar::motionFolds(generic, fitted, motion));
    animationCheck = motionFoldsJson(folds, motion,
                                     static_cast<std::size_t>(config.getInt("export.motion_fold_tolerance")));
    animationCheck["ms"] =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - checkStart).count();
    if (animationCheck.contains("warning"))
      context.warn("export", animationCheck["warning"].get<std::string>());
  }

  exporter::AvatarExport avatar;
  avatar.structure = &generic;
  avatar.positions = fitted.restPositions;
  avatar.jointCentres = fitted.restJointCentres;
  avatar.texture = texture ? &*texture : nullptr;
  avatar.motion = &motion;
  // The capture pose, kept as a named pose (the .glb's second animation, "capture_pose"; DESIGN 7.5).
  animation::Motion capturePose;
  capturePose.name = "capture_pose";
  capturePose.joints = animation::hanimSkeleton().names;
  capturePose.frameCount = 1;
  capturePose.rotations = fitted.pose.rotations;
  capturePose.rootTranslation = {fitted.pose.rootTranslation};
  avatar.pose = &capturePose;
  avatar.name = config.getString("export.name");
  avatar.info = {{"session", context.sessionId}, {"generator", "station " STATION_VERSION}};
  json files = json::object();
  using Clock = std::chrono::steady_clock;
  auto ms = [](Clock::time_point since) {
    return std::chrono::duration<double, std::milli>(Clock::now() - since).count();
  };
  const auto exportStart = Clock::now();
  for (const std::string& format : config.getStringList("export.formats")) {
    const fs::path path = l.body() / ("avatar." + format);
    Status written =
        format == "wrl"   ? exporter::writeWrl(path, avatar)
        : format == "x3d" ? exporter::writeX3d(path, avatar)
        : format == "glb"
            ? exporter::writeGlb(path, avatar)
            : Status(Error(ErrorCode::kInvalidArgument,
                           "export.formats: unknown format '" + format + "' (allowed: wrl, x3d, glb)"));
    STATION_TRY(written);
    files[format] = "body/avatar." + format;
  }
  const double exportMs = ms(exportStart);
  context.progress.event({"progress", "export", "", 1, 3, "rendering previews"});
  const auto previewStart = Clock::now();
  STATION_TRY(writePreviews(context, generic, fitted, texture ? &*texture : nullptr, files));
  const double previewMs = ms(previewStart);
  context.progress.event({"progress", "export", "", 2, 3, "writing the report"});
  const auto reportStart = Clock::now();
  STATION_TRY(writeReport(context, avatar, files, animationCheck));
  return json{
      {"files", files},           {"animation", animationCheck},  {"export_ms", exportMs},
      {"previews_ms", previewMs}, {"report_ms", ms(reportStart)}, {"message", "avatar and report written"}};
}

}  // namespace station
