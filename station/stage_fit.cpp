// The fit stage: photo-cloning from the stored photos (an operator's edited features.json wins; with no
// working camera, from views rendered of scan.ply), then refinement onto scan.ply when there is one and
// fitting.refine.enabled, post-processing and measurements.
// Writes body/fit.json, body/features.json, body/avatar.png, body/avatar_photo.ply, body/avatar_capture.ply.
#include <array>
#include <map>
#include <optional>
#include <system_error>
#include <tuple>

#include "acquisition/fusion/fusion.h"
#include "acquisition/import/scan_views.h"
#include "acquisition/store/raw_store.h"
#include "core/fs.h"
#include "core/meshio/mesh_io.h"
#include "fitting/avatar/avatar.h"
#include "fitting/avatar/avatar_io.h"
#include "fitting/body/generic_body.h"
#include "fitting/hanim/hanim.h"
#include "fitting/measure/measure.h"
#include "fitting/photo/photo_clone.h"
#include "fitting/post/post.h"
#include "fitting/refine/refine.h"
#include "station/pipeline.h"
#include "station/scoring.h"

namespace station {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// The photo and the empty-booth plate of every working camera, and the cameras that gave no photo.
struct CameraPhotos {
  std::vector<photo::PhotoView> views;
  std::vector<std::string> silent;  // ids of the cameras that failed or stored no shot
};
Result<CameraPhotos> photoViews(const StageContext& context) {
  STATION_ASSIGN_OR_RETURN(const std::vector<acquisition::RawDevice> devices,
                           acquisition::loadRawCapture(context.layout.raw()));
  CameraPhotos out;
  for (const acquisition::RawDevice& d : devices) {
    if (d.info.kind != DeviceKind::kPhoto) continue;
    const acquisition::RawFrameEntry* plate = d.firstPlate();
    const acquisition::RawFrameEntry* shot = d.lastShot();
    if (d.failed || !shot) {
      out.silent.push_back(d.info.id);
      continue;
    }
    if (!plate) {
      return Error(ErrorCode::kInvalidArgument,
                   "camera " + d.info.id +
                       " has no empty-booth plate: photo-cloning needs one "
                       "(set capture.plate_frames to 1 or more and capture again)");
    }
    photo::PhotoView v;
    v.name = d.info.id;
    STATION_ASSIGN_OR_RETURN(v.image, acquisition::readRawPhoto(d, *shot));
    STATION_ASSIGN_OR_RETURN(v.plate, acquisition::readRawPhoto(d, *plate));
    v.camera = d.calibration.camera;
    STATION_TRY(writePng(context.layout.photos() / (d.info.id + ".png"), v.image));
    out.views.push_back(std::move(v));
  }
  return out;
}

// Stand-in photos rendered of the scan, for a session with a scan and no working camera.
Result<std::vector<photo::PhotoView>> scanViews(const StageContext& context, const acquisition::Scan& scan) {
  STATION_ASSIGN_OR_RETURN(std::vector<acquisition::ScanView> rendered,
                           acquisition::renderScanViews(scan.mesh));
  std::vector<photo::PhotoView> views;
  for (acquisition::ScanView& r : rendered) {
    photo::PhotoView v;
    v.name = r.name;
    v.image = std::move(r.image);
    v.plate = std::move(r.plate);
    v.camera = r.camera;
    STATION_TRY(
        writePng(context.layout.photos() / (SessionLayout::kScanViewPrefix + r.name + ".png"), v.image));
    views.push_back(std::move(v));
  }
  return views;
}

// Points the operator placed in body/features.json (only those; automatic points are found again).
Result<std::optional<photo::Features>> operatorFeatures(const StageContext& context) {
  if (!fs::exists(context.layout.features())) return std::optional<photo::Features>();
  STATION_ASSIGN_OR_RETURN(const std::string text, readFile(context.layout.features()));
  STATION_ASSIGN_OR_RETURN(photo::Features all,
                           photo::featuresFromJson(text, context.layout.features().string()));
  photo::Features edited;
  std::size_t count = 0;
  for (const photo::ViewFeatures& v : all.views) {
    for (const photo::FeaturePoint& p : v.points) {
      if (p.source != photo::FeatureSource::kOperator) continue;
      edited.view(v.view).set(p);
      ++count;
    }
  }
  if (count == 0) return std::optional<photo::Features>();
  context.note("fit", "using " + std::to_string(count) + " feature point(s) placed by the operator");
  return std::optional<photo::Features>(std::move(edited));
}

json parse(const std::string& text) {
  return json::parse(text);
}

// The avatar's measurements against the same measurements taken on the truth mesh with the truth joints
// (mm, avatar minus truth); null when the truth lacks a landmark measureMesh needs. error_truth_landmarks_mm
// measures the avatar's surface with the truth's joints: what is left there is the surface (shape), the rest
// of error_mm is where the avatar's joints placed the measurement.
json measurementErrors(const Mesh& truth, const Mesh& avatar, const json& truthJoints,
                       const std::vector<measure::Measurement>& avatarMeasurements) {
  measure::Landmarks landmarks;
  for (auto it = truthJoints.begin(); it != truthJoints.end(); ++it) {
    const json& p = it.value();
    landmarks[it.key()] = Vec3(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
  }
  std::vector<measure::Missing> notOnTruth, notWithTruthLandmarks;  // compared where both were taken
  auto onTruth = measure::measureMesh(truth, landmarks, 0.0, &notOnTruth);
  if (!onTruth) return json{{"error", onTruth.error().message()}};
  auto sameLandmarks = measure::measureMesh(avatar, landmarks, 0.0, &notWithTruthLandmarks);
  json out = json::object();
  for (const measure::Measurement& t : *onTruth) {
    for (const measure::Measurement& a : avatarMeasurements) {
      if (a.key != t.key) continue;
      out[t.key] = {{"truth_m", t.value}, {"avatar_m", a.value}, {"error_mm", 1000 * (a.value - t.value)}};
    }
    if (!sameLandmarks || !out.contains(t.key)) continue;
    for (const measure::Measurement& s : *sameLandmarks)
      if (s.key == t.key) out[t.key]["error_truth_landmarks_mm"] = 1000 * (s.value - t.value);
  }
  return out;
}

// The short form of a distance summary: points, mean and p95 (mm).
json pointsMeanP95(const SurfaceDistances& s) {
  return {{"points", s.points}, {"mean_mm", 1000 * s.mean}, {"p95_mm", 1000 * s.p95}};
}

// Avatar against the truth (simulated sessions): surface distances both ways, joint centres and
// measurements.
Result<json> truthScore(const StageContext& context, const Mesh& avatar, const avatar::FittedBody& fitted,
                        const std::vector<measure::Measurement>& measurements) {
  const fs::path reference = context.layout.truth() / "reference.ply";
  if (!fs::exists(reference)) return json();
  STATION_ASSIGN_OR_RETURN(const Mesh truth, readMesh(reference));
  STATION_ASSIGN_OR_RETURN(const std::vector<double> toTruthPoints, pointDistances(avatar, truth));
  STATION_ASSIGN_OR_RETURN(const std::vector<double> fromTruthPoints, pointDistances(truth, avatar));
  json out{{"avatar_to_truth", summariseDistances(toTruthPoints, 0.002).toJson(0.002)},
           {"truth_to_avatar", summariseDistances(fromTruthPoints, 0.008).toJson(0.008)}};
  // Per unit of surface as well (each vertex weighted by its area), both ways.
  for (auto [key, mesh, d] : {std::tuple<const char*, const Mesh*, const std::vector<double>*>{
                                  "avatar_to_truth", &avatar, &toTruthPoints},
                              {"truth_to_avatar", &truth, &fromTruthPoints}}) {
    const WeightedDistances w = areaWeightedDistances(*mesh, *d);
    out[key]["area_mean_mm"] = 1000 * w.mean;
    out[key]["area_p95_mm"] = 1000 * w.p95;
  }
  // Truth -> avatar on the truth's outer surface only: the MakeHuman body's mouth and eye sockets are
  // cavities no scanner sees and no avatar has (it has no teeth or eyes to close them).
  {
    const std::vector<std::uint8_t> exposed = exposedVertices(truth);
    std::vector<double> outer;
    for (std::size_t v = 0; v < fromTruthPoints.size() && v < exposed.size(); ++v)
      if (exposed[v]) outer.push_back(fromTruthPoints[v]);
    json& o = out["truth_to_avatar_outer"];
    o = summariseDistances(outer, 0.008).toJson(0.008);
    o["cavity_points"] = fromTruthPoints.size() - outer.size();
    const WeightedDistances w = areaWeightedDistances(truth, fromTruthPoints, exposed);
    o["area_mean_mm"] = 1000 * w.mean;
    o["area_p95_mm"] = 1000 * w.p95;
  }
  // Where the avatar is off: avatar -> truth by body part (the vertex's owning segment).
  const body::GenericBody& generic = body::buildGenericBody();
  if (toTruthPoints.size() == generic.grid.size()) {
    std::map<std::string, std::vector<double>> byPart;
    for (std::size_t v = 0; v < toTruthPoints.size(); ++v) {
      const int segment = generic.grid[v].segment;
      if (segment < 0) continue;
      byPart[std::string(bodyPartOfSegment(hanim::joints()[segment].segment))].push_back(toTruthPoints[v]);
    }
    json parts = json::object();
    for (auto& [part, d] : byPart) {
      const SurfaceDistances s = summariseDistances(std::move(d), 0.002);
      parts[part] = pointsMeanP95(s);
    }
    out["avatar_to_truth_by_part"] = parts;
    // Observed regions (skin projected onto the scan) and holes (every other vertex: photo shape kept,
    // blended or feature-superior), the split the refinement targets are stated in.
    std::vector<double> observed, holes;
    for (std::size_t v = 0; v < toTruthPoints.size() && v < fitted.provenance.size(); ++v)
      (fitted.provenance[v] == avatar::Provenance::kScan ? observed : holes).push_back(toTruthPoints[v]);
    for (auto [key, d] : {std::pair<const char*, std::vector<double>*>{"avatar_to_truth_observed", &observed},
                          {"avatar_to_truth_holes", &holes}}) {
      const SurfaceDistances s = summariseDistances(std::move(*d), 0.002);
      out[key] = pointsMeanP95(s);
    }
  }
  const fs::path joints = context.layout.truth() / "joints.json";
  if (fs::exists(joints)) {
    STATION_ASSIGN_OR_RETURN(const std::string text, readFile(joints));
    STATION_ASSIGN_OR_RETURN(const std::vector<Vec3> centres, avatar::captureJointCentres(fitted));
    const json truthJoints = parse(text).at("joints");
    double sum = 0;
    std::size_t n = 0;
    json perJoint = json::object(), offsets = json::object();
    const auto& defs = hanim::joints();
    for (std::size_t j = 0; j < defs.size(); ++j) {
      const std::string name(defs[j].name);
      if (!truthJoints.contains(name)) continue;
      const json& p = truthJoints[name];
      const Vec3 offset = centres[j] - Vec3(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
      const double e = offset.norm();
      perJoint[name] = e * 1000;
      offsets[name] = {1000 * offset.x(), 1000 * offset.y(), 1000 * offset.z()};
      sum += e;
      ++n;
    }
    // offset_mm: avatar minus truth (x, y, z): what is systematic (skeleton conventions) shows across bodies.
    out["joints"] = {{"compared", n},
                     {"mean_mm", n ? 1000 * sum / n : 0.0},
                     {"per_joint_mm", perJoint},
                     {"offset_mm", offsets}};
    if (n > 0) {
      out["measurements"] = measurementErrors(truth, avatar, truthJoints, measurements);
    } else {
      // A truth without a skeleton (a body file): its measurements are taken with the avatar's joints to aim
      // the planes, so what is compared is the surface alone.
      json avatarJoints = json::object();
      for (std::size_t j = 0; j < defs.size(); ++j)
        avatarJoints[std::string(defs[j].name)] = {centres[j].x(), centres[j].y(), centres[j].z()};
      out["measurements"] = measurementErrors(truth, avatar, avatarJoints, measurements);
      out["measurements_landmarks"] = "avatar";
    }
  }
  return out;
}

}  // namespace

Result<json> runFitStage(const StageContext& context) {
  const Config& config = context.config.config;
  const body::GenericBody& generic = body::buildGenericBody();
  json summary;

  // 1. Photo-cloning: from the photos, or from views of the scan when no camera gave one.
  STATION_ASSIGN_OR_RETURN(CameraPhotos cameras, photoViews(context));
  std::vector<photo::PhotoView> views = std::move(cameras.views);
  STATION_ASSIGN_OR_RETURN(photo::PhotoOptions photoOptions, photo::photoOptionsFromConfig(config));
  STATION_ASSIGN_OR_RETURN(const refine::RefineOptions refineOptions,
                           refine::refineOptionsFromConfig(config));
  const bool haveScan = fs::exists(context.layout.scan());
  const bool refining = refineOptions.enabled && haveScan;
  std::optional<acquisition::Scan> scan;
  const bool fromScanViews = views.empty() && haveScan;
  if (views.empty() && !haveScan) {
    return Error(
        ErrorCode::kInvalidArgument,
        "no working camera and no scan: photo-cloning needs at least a front and a side photo (see the "
        "capture stage's warnings in the report)");
  }
  if (fromScanViews) {
    STATION_ASSIGN_OR_RETURN(scan, acquisition::readScan(context.layout.scan()));
    STATION_ASSIGN_OR_RETURN(views, scanViews(context, *scan));
    std::string which, action = "add body cameras (capture.devices) for the visitor's photos";
    for (const std::string& id : cameras.silent)
      which += (which.empty() ? " (" : ", ") + id;
    if (!cameras.silent.empty()) {
      which += ": the capture stage's warnings say why)";
      action = "reconnect the cameras and scan the visitor again for their photos and face";
    }
    context.warn("fit", "no camera gave a photo" + which +
                            ": the photo shape comes from views rendered of the scan (photos/scan_*.png), so "
                            "the avatar's texture is the scan's colour and its shape is guessed where the "
                            "scan has holes (often the top of the head); " +
                            action);
  }
  // The wrist turn serves photo-only sessions: where a scan follows, refinement fits the hands to it from the
  // straight generic hand better than from a turned one (whole chain: avatar -> truth mean +0.2..+1.1 mm on
  // four of six bodies with the turn).
  // The foot tops fitted in the other side view likewise (whole chain: holes p95 +0.3..+1.6 mm with them),
  // and the shoulder tops fitted to the front silhouette (whole chain, session 12: truth -> avatar per area
  // +0.3..+0.6 mm on three of six bodies, base's neck p95 1.3 -> 6.3 mm: refinement blends the scan's
  // displacements over the unscanned shoulder top and the moved photo shape no longer meets it).
  if (refining) {
    photoOptions.fitHands = false;
    photoOptions.fitFootTops = false;
    photoOptions.fitShoulderTops = false;
  }
  photoOptions.viewsOfScan = fromScanViews;
  // The texture is baked once, on the finished skin (below): refinement and post-processing move the skin,
  // along the surface too, so the photo clone's own atlas would only be thrown away.
  const bool bakeTexture = photoOptions.texture;
  photoOptions.texture = false;
  STATION_ASSIGN_OR_RETURN(const std::optional<photo::Features> edited, operatorFeatures(context));
  context.progress.event(
      {"progress", "fit", "", 0, 4, "photo-cloning from " + std::to_string(views.size()) + " photos"});
  Result<photo::PhotoCloneResult> cloned =
      photo::photoClone(generic, views, photoOptions, edited ? &*edited : nullptr);
  if (!cloned && fromScanViews) {
    return Error(
        cloned.error().code(),
        "photo-cloning found no standing person in the views rendered of the scan (" +
            context.layout.photos().string() + "/scan_*.png): " + cloned.error().message() +
            ". Check that scan_import.path is a whole-body scan of one person standing with the arms "
            "20-45 degrees from the body, or add body cameras");
  }
  STATION_ASSIGN_OR_RETURN(photo::PhotoCloneResult clone, std::move(cloned));
  for (const std::string& w : clone.warnings)
    context.warn("fit", w);
  STATION_TRY(writeFileAtomic(context.layout.features(), photo::featuresToJson(clone.features)));
  {
    STATION_ASSIGN_OR_RETURN(const Mesh photoMesh, avatar::captureMesh(generic, clone.body));
    STATION_TRY(writeFileAtomic(context.layout.avatarPhoto(), encodePly(photoMesh)));
  }
  json silhouettes = json::array();
  for (const photo::ViewSilhouette& s : clone.silhouettes)
    silhouettes.push_back(
        {{"view", s.view}, {"confidence", s.confidence}, {"area_fraction", s.areaFraction}});
  summary["photo"] = {{"views", views.size()},      {"source", fromScanViews ? "scan" : "cameras"},
                      {"silhouettes", silhouettes}, {"operator_points", edited.has_value()},
                      {"ms", clone.timings.total},  {"warnings", clone.warnings}};
  avatar::FittedBody fitted = std::move(clone.body);

  // 2. Refinement onto the scan, 3. post-processing.
  std::optional<refine::ScanIndex> scanIndex;  // one acceleration structure for refinement and post
  if (refining) {
    if (!scan) {
      STATION_ASSIGN_OR_RETURN(scan, acquisition::readScan(context.layout.scan()));
    }
    context.progress.event({"progress", "fit", "", 1, 4, "refining onto the scan"});
    STATION_ASSIGN_OR_RETURN(scanIndex, refine::buildScanIndex(scan->mesh, scan->confidence));
    STATION_ASSIGN_OR_RETURN(const refine::RefineReport refined,
                             refine::refineToScan(generic, *scanIndex, refineOptions, fitted));
    for (const std::string& w : refined.warnings)
      context.warn("fit", w);
    summary["refine"] = parse(refine::refineReportJson(refined));
  } else {
    summary["refine"] = {{"skipped", refineOptions.enabled ? "no scan (photo-only session)"
                                                           : "fitting.refine.enabled is false"}};
  }
  context.progress.event({"progress", "fit", "", 2, 4, "post-processing"});
  STATION_ASSIGN_OR_RETURN(const post::PostReport postReport,
                           post::postProcess(generic, scanIndex ? &*scanIndex : nullptr, {}, fitted));
  for (const std::string& w : postReport.warnings)
    context.warn("fit", w);
  summary["post"] = parse(post::postReportJson(postReport));

  // 4. Measurements.
  context.progress.event({"progress", "fit", "", 3, 4, "measuring"});
  // A measurement the avatar's surface does not give is left out with a warning: the avatar is delivered.
  std::vector<measure::Missing> missing;
  STATION_ASSIGN_OR_RETURN(const std::vector<measure::Measurement> measurements,
                           measure::measureAvatar(generic, fitted, &missing));
  summary["measurements"] = parse(measure::measurementsJson(measurements));
  json notTaken = json::array();
  for (const measure::Missing& m : missing) {
    context.warn("fit", "measurement " + m.key + " not taken: " + m.reason);
    notTaken.push_back({{"key", m.key}, {"reason", m.reason}});
  }
  if (!missing.empty()) summary["measurements_missing"] = notTaken;

  STATION_TRY(avatar::writeFitted(context.layout.fit(), fitted));
  STATION_ASSIGN_OR_RETURN(const Mesh captured, avatar::captureMesh(generic, fitted));
  STATION_TRY(writeFileAtomic(context.layout.avatarCapture(), encodePly(captured)));
  // The texture from the photos onto the finished skin: refinement and post-processing moved it, along the
  // surface too (the elbow rings slide onto the scan's bend), so the photo clone's atlas would sit beside it.
  if (bakeTexture) {
    STATION_ASSIGN_OR_RETURN(const ImageRgb8 texture,
                             photo::retexture(generic, views, clone.silhouettes, photoOptions, captured));
    STATION_TRY(writePng(context.layout.texture(), texture));
  }

  // Provenance shares.
  std::array<std::size_t, 5> counts{};
  for (avatar::Provenance p : fitted.provenance)
    ++counts[static_cast<std::size_t>(p)];
  json shares = json::object();
  for (std::size_t k = 0; k < counts.size(); ++k)
    shares[avatar::provenanceName(static_cast<avatar::Provenance>(k))] =
        fitted.provenance.empty() ? 0.0 : double(counts[k]) / fitted.provenance.size();
  summary["provenance"] = shares;
  STATION_ASSIGN_OR_RETURN(const json truth, truthScore(context, captured, fitted, measurements));
  if (!truth.is_null()) summary["truth"] = truth;
  summary["message"] = std::string("avatar fitted") + (refining        ? " to the scan"
                                                       : fromScanViews ? " from views of the scan"
                                                                       : " from the photos only");
  return summary;
}

}  // namespace station
