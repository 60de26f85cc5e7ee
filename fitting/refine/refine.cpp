// refineToScan: alignment, posture correction and projection in order, with timings and a report.
#include "fitting/refine/refine.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>

#include "fitting/refine/stages.h"

namespace station::refine {
namespace {

double msSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

// Mean and 95th percentile of |d| over finite values.
void absStats(const std::vector<float>& d, double& mean, double& p95) {
  std::vector<double> a;
  for (float x : d)
    if (std::isfinite(x)) a.push_back(std::abs(x));
  mean = p95 = 0;
  if (a.empty()) return;
  for (double x : a)
    mean += x;
  mean /= static_cast<double>(a.size());
  const std::size_t k =
      std::min(a.size() - 1, static_cast<std::size_t>(0.95 * static_cast<double>(a.size())));
  std::nth_element(a.begin(), a.begin() + k, a.end());
  p95 = a[k];
}

}  // namespace

ConfigSchema refineConfigSchema() {
  const RefineOptions d;
  ConfigSchema s;
  const std::string p = "fitting.refine.";
  s.addBool(p + "enabled", d.enabled,
            "refine the photo-cloned body onto the scan (false: keep the photo shape)");
  s.addInt(p + "similarity_iterations", d.similarityIterations, 0, 50, "", "scale + translation ICP rounds");
  s.addInt(p + "rigid_iterations", d.rigidIterations, 0, 50, "", "rigid point-to-plane ICP rounds");
  s.addDouble(p + "align_max_distance", d.alignMaxDistance, 0.005, 1.0, "m",
              "alignment ignores correspondences farther than this");
  s.addDouble(p + "align_min_scale", d.alignMinScale, 0.5, 1.0, "",
              "smallest uniform scale alignment may apply");
  s.addDouble(p + "align_max_scale", d.alignMaxScale, 1.0, 2.0, "",
              "largest uniform scale alignment may apply");
  s.addBool(p + "correct_posture", d.correctPosture,
            "fit shoulder/elbow/hip/knee/spine rotations to the scan");
  s.addInt(p + "posture_iterations", d.postureIterations, 0, 20, "", "passes over the joint chain");
  s.addDouble(p + "posture_max_distance", d.postureMaxDistance, 0.005, 0.5, "m",
              "posture correspondences farther than this are ignored");
  s.addDouble(p + "posture_max_angle_deg", d.postureMaxAngleDeg, 0.0, 90.0, "deg",
              "largest correction of one joint in one pass");
  s.addInt(
      p + "extremity_posture_passes", d.extremityPosturePasses, 0, 20, "",
      "posture passes over the hands and feet alone (wrists, ankles, toes, finger and thumb joints) after "
      "the passes over the whole chain");
  s.addDouble(p + "extremity_posture_max_normal_angle_deg", d.extremityPostureMaxNormalAngleDeg, 0.0, 90.0,
              "deg",
              "hand/foot posture pairs whose scan normal differs more from the skin normal are ignored");
  s.addBool(p + "fit_hand_lengths", d.fitHandLengths,
            "stretch or shorten each hand along its axis so its fingertips reach as far as the scan's");
  s.addDouble(p + "hand_length_max_change", d.handLengthMaxChange, 0.0, 0.5, "",
              "largest relative change of a hand's length");
  s.addBool(p + "fit_head", d.fitHead, "fit the head's position, per-axis scale and turn to the scan");
  s.addInt(p + "head_iterations", d.headIterations, 0, 50, "", "head fit rounds");
  s.addDouble(p + "head_min_scale", d.headMinScale, 0.5, 1.0, "", "smallest head scale along an axis");
  s.addDouble(p + "head_max_scale", d.headMaxScale, 1.0, 2.0, "", "largest head scale along an axis");
  s.addDouble(p + "head_stay_weight", d.headStayWeight, 0.0, 10.0, "",
              "weight of head skin without a scan point staying in place (vs 1 per scan pair)");
  s.addBool(p + "keep_unscanned_crown", d.keepUnscannedCrown,
            "skull skin no scan reaches (hair) keeps the photo clone's place instead of following the neck's "
            "posture");
  s.addBool(p + "bust_row", d.bustRow,
            "the torso ring nearest the scan's bust level moves onto it before projection (sliding along the "
            "skin), so the bust is not cut between two rings");
  s.addDouble(p + "max_distance", d.maxDistance, 0.001, 0.5, "m",
              "scan hits farther along the normal are refused");
  s.addDouble(p + "max_normal_angle_deg", d.maxNormalAngleDeg, 0.0, 180.0, "deg",
              "hits whose scan normal differs more from the vertex normal are refused");
  s.addDouble(p + "min_confidence", d.minConfidence, 0.0, 1.0, "",
              "hits with lower scan confidence are refused");
  s.addDouble(p + "max_step", d.maxStep, 0.0005, 0.5, "m",
              "hits that differ from the neighbours' median distance by more are refused as spikes");
  s.addDouble(p + "feature_min_confidence", d.featureMinConfidence, 0.0, 1.0, "",
              "scan confidence needed to move a face-feature vertex (eyes, nose, mouth, ears)");
  s.addDouble(p + "feature_max_distance", d.featureMaxDistance, 0.0, 0.5, "m",
              "largest move of a face-feature vertex onto the scan");
  s.addDouble(p + "extremity_min_confidence", d.extremityMinConfidence, 0.0, 1.0, "",
              "scan confidence needed to move a hand or foot vertex onto the scan");
  s.addDouble(p + "extremity_max_distance", d.extremityMaxDistance, 0.0, 0.5, "m",
              "largest move of a hand or foot vertex onto the scan");
  s.addDouble(p + "extremity_max_normal_angle_deg", d.extremityMaxNormalAngleDeg, 0.0, 180.0, "deg",
              "hand/foot hits whose scan normal differs more from the vertex normal are refused");
  s.addInt(p + "projection_rounds", d.projectionRounds, 1, 10, "", "project, smooth, project again");
  s.addInt(p + "smoothing_iterations", d.smoothingIterations, 0, 100, "", "Laplacian passes between rounds");
  s.addDouble(p + "smoothing_weight", d.smoothingWeight, 0.01, 1.0, "", "step of each Laplacian pass");
  s.addInt(p + "blend_iterations", d.blendIterations, 0, 10000, "",
           "diffusion passes carrying displacement into refused vertices");
  s.addInt(p + "displacement_smoothing", d.displacementSmoothing, 0, 100, "",
           "passes averaging accepted displacements after the last round (denoising)");
  s.addInt(p + "reland_passes", d.relandPasses, 0, 10, "",
           "passes landing untangled skin on the scan again after the folds are resolved (0 = off)");
  s.addDouble(p + "reland_distance", d.relandDistance, 0.0005, 0.1, "m", "largest re-landing move");
  s.addDouble(p + "blended_threshold", d.blendedThreshold, 0.0, 0.1, "m",
              "refused vertices moved more than this are marked blended, else photo");
  return s;
}

Result<RefineOptions> refineOptionsFromConfig(const Config& c) {
  RefineOptions o;
  const std::string p = "fitting.refine.";
  o.enabled = c.getBool(p + "enabled");
  o.similarityIterations = static_cast<int>(c.getInt(p + "similarity_iterations"));
  o.rigidIterations = static_cast<int>(c.getInt(p + "rigid_iterations"));
  o.alignMaxDistance = c.getDouble(p + "align_max_distance");
  o.alignMinScale = c.getDouble(p + "align_min_scale");
  o.alignMaxScale = c.getDouble(p + "align_max_scale");
  o.correctPosture = c.getBool(p + "correct_posture");
  o.postureIterations = static_cast<int>(c.getInt(p + "posture_iterations"));
  o.postureMaxDistance = c.getDouble(p + "posture_max_distance");
  o.postureMaxAngleDeg = c.getDouble(p + "posture_max_angle_deg");
  o.extremityPosturePasses = static_cast<int>(c.getInt(p + "extremity_posture_passes"));
  o.extremityPostureMaxNormalAngleDeg = c.getDouble(p + "extremity_posture_max_normal_angle_deg");
  o.fitHandLengths = c.getBool(p + "fit_hand_lengths");
  o.handLengthMaxChange = c.getDouble(p + "hand_length_max_change");
  o.fitHead = c.getBool(p + "fit_head");
  o.headIterations = static_cast<int>(c.getInt(p + "head_iterations"));
  o.headMinScale = c.getDouble(p + "head_min_scale");
  o.headMaxScale = c.getDouble(p + "head_max_scale");
  o.headStayWeight = c.getDouble(p + "head_stay_weight");
  o.keepUnscannedCrown = c.getBool(p + "keep_unscanned_crown");
  o.bustRow = c.getBool(p + "bust_row");
  o.maxDistance = c.getDouble(p + "max_distance");
  o.maxNormalAngleDeg = c.getDouble(p + "max_normal_angle_deg");
  o.minConfidence = c.getDouble(p + "min_confidence");
  o.maxStep = c.getDouble(p + "max_step");
  o.featureMinConfidence = c.getDouble(p + "feature_min_confidence");
  o.featureMaxDistance = c.getDouble(p + "feature_max_distance");
  o.extremityMinConfidence = c.getDouble(p + "extremity_min_confidence");
  o.extremityMaxDistance = c.getDouble(p + "extremity_max_distance");
  o.extremityMaxNormalAngleDeg = c.getDouble(p + "extremity_max_normal_angle_deg");
  o.projectionRounds = static_cast<int>(c.getInt(p + "projection_rounds"));
  o.smoothingIterations = static_cast<int>(c.getInt(p + "smoothing_iterations"));
  o.smoothingWeight = c.getDouble(p + "smoothing_weight");
  o.blendIterations = static_cast<int>(c.getInt(p + "blend_iterations"));
  o.displacementSmoothing = static_cast<int>(c.getInt(p + "displacement_smoothing"));
  o.blendedThreshold = c.getDouble(p + "blended_threshold");
  o.relandPasses = static_cast<int>(c.getInt(p + "reland_passes"));
  o.relandDistance = c.getDouble(p + "reland_distance");
  STATION_TRY(checkRefineOptions(o));
  return o;
}

Status checkRefineOptions(const RefineOptions& o) {
  auto bad = [](const std::string& what) {
    return Error(ErrorCode::kInvalidArgument, "fitting.refine." + what);
  };
  if (o.similarityIterations < 0 || o.rigidIterations < 0 || o.postureIterations < 0)
    return bad("*_iterations must be >= 0");
  if (o.extremityPosturePasses < 0 ||
      !(o.extremityPostureMaxNormalAngleDeg >= 0 && o.extremityPostureMaxNormalAngleDeg <= 90))
    return bad("extremity_posture_passes must be >= 0 and extremity_posture_max_normal_angle_deg in [0, 90]");
  if (!(o.alignMinScale > 0 && o.alignMinScale <= 1.0 && o.alignMaxScale >= 1.0))
    return bad("align_min_scale must be in (0, 1] and align_max_scale >= 1");
  if (!(o.alignMaxDistance > 0) || !(o.postureMaxDistance > 0) || !(o.maxDistance > 0))
    return bad("align_max_distance, posture_max_distance and max_distance must be > 0 (metres)");
  if (!(o.maxNormalAngleDeg >= 0 && o.maxNormalAngleDeg <= 180))
    return bad("max_normal_angle_deg must be in [0, 180]");
  if (!(o.minConfidence >= 0 && o.minConfidence <= 1 && o.featureMinConfidence >= 0 &&
        o.featureMinConfidence <= 1))
    return bad("min_confidence and feature_min_confidence must be in [0, 1]");
  if (!(o.maxStep > 0) || !(o.featureMaxDistance >= 0))
    return bad("max_step must be > 0, feature_max_distance >= 0");
  if (!(o.extremityMinConfidence >= 0 && o.extremityMinConfidence <= 1) || !(o.extremityMaxDistance >= 0) ||
      !(o.extremityMaxNormalAngleDeg >= 0 && o.extremityMaxNormalAngleDeg <= 180))
    return bad(
        "extremity_min_confidence must be in [0, 1], extremity_max_distance >= 0 and "
        "extremity_max_normal_angle_deg in [0, 180]");
  if (!(o.handLengthMaxChange >= 0 && o.handLengthMaxChange < 1))
    return bad("hand_length_max_change must be in [0, 1)");
  if (o.headIterations < 0 || !(o.headMinScale > 0 && o.headMinScale <= 1.0 && o.headMaxScale >= 1.0) ||
      !(o.headStayWeight >= 0))
    return bad(
        "head_iterations must be >= 0, head_min_scale in (0, 1], head_max_scale >= 1 and head_stay_weight >= "
        "0");
  if (o.projectionRounds < 1) return bad("projection_rounds must be >= 1");
  if (!(o.smoothingWeight > 0 && o.smoothingWeight <= 1)) return bad("smoothing_weight must be in (0, 1]");
  if (o.relandPasses < 0 || !(o.relandDistance > 0))
    return bad("reland_passes must be >= 0 and reland_distance > 0 (metres)");
  if (o.smoothingIterations < 0 || o.blendIterations < 0 || o.displacementSmoothing < 0)
    return bad("smoothing_iterations, blend_iterations and displacement_smoothing must be >= 0");
  return ok();
}

Result<RefineReport> refineToScan(const body::GenericBody& generic, const Mesh& scan,
                                  std::span<const float> confidence, const RefineOptions& options,
                                  avatar::FittedBody& fitted) {
  const auto start = std::chrono::steady_clock::now();
  STATION_TRY(checkRefineOptions(options));
  STATION_TRY(avatar::checkFitted(generic, fitted));
  STATION_ASSIGN_OR_RETURN(const ScanIndex index, buildScanIndex(scan, confidence));
  const double indexMs = msSince(start);
  STATION_ASSIGN_OR_RETURN(RefineReport report, refineToScan(generic, index, options, fitted));
  report.indexMs = indexMs;
  report.totalMs = msSince(start);
  return report;
}

Result<RefineReport> refineToScan(const body::GenericBody& generic, const ScanIndex& index,
                                  const RefineOptions& options, avatar::FittedBody& fitted) {
  const auto start = std::chrono::steady_clock::now();
  STATION_TRY(checkRefineOptions(options));
  STATION_TRY(avatar::checkFitted(generic, fitted));
  if (index.mesh == nullptr || index.caster.triangleCount() != index.mesh->triangles.size())
    return Error(ErrorCode::kInvalidArgument,
                 "refine: the scan index is empty or does not match its mesh; build it with buildScanIndex");
  RefineReport report;
  {
    STATION_ASSIGN_OR_RETURN(const std::vector<float> initial,
                             scanDistances(generic, index, fitted, options.maxDistance));
    absStats(initial, report.initialDistanceMean, report.initialDistanceP95);
  }
  if (!options.enabled) {
    STATION_ASSIGN_OR_RETURN(fitted.scanDistance, scanDistances(generic, index, fitted, options.maxDistance));
    absStats(fitted.scanDistance, report.scanDistanceMean, report.scanDistanceP95);
    report.warnings.push_back("refinement disabled (fitting.refine.enabled = false): photo shape kept");
    report.totalMs = msSince(start);
    return report;
  }
  STATION_ASSIGN_OR_RETURN(const std::vector<Vec3> photoCapture, avatar::capturePositions(generic, fitted));
  auto t0 = std::chrono::steady_clock::now();
  STATION_ASSIGN_OR_RETURN(const AlignResult align, alignToScan(generic, index, options, fitted));
  report.alignMs = msSince(t0);
  report.alignScale = align.scale;
  report.alignTranslation = align.translation;
  report.alignRotationDeg = align.rotationDeg;
  report.iterations += align.iterations;
  if (align.correspondences < 200)
    report.warnings.push_back("alignment found only " + std::to_string(align.correspondences) +
                              " correspondences: is the scan in the world frame and in metres?");
  t0 = std::chrono::steady_clock::now();
  // Posture over the whole chain, then the hand lengths (before the fingers curl onto the scan: a finger
  // too long curls to fit), then the passes over the hands and feet alone.
  auto fitLengths = [&]() -> Status {
    if (!options.fitHandLengths) return Status{};
    const auto l0 = std::chrono::steady_clock::now();
    STATION_ASSIGN_OR_RETURN(const LengthFitResult lengths, fitHandLengths(generic, index, options, fitted));
    report.lengthsMs = msSince(l0);
    for (const LengthFitResult::Part& p : lengths.parts)
      report.lengths.push_back({p.joint, p.scale, p.scanPoints});
    return Status{};
  };
  if (options.correctPosture) {
    STATION_ASSIGN_OR_RETURN(const PostureResult posture,
                             correctPosture(generic, index, options, fitted, fitLengths));
    report.postureMaxChangeDeg = posture.maxChangeDeg;
    for (const PostureResult::Change& c : posture.changes)
      report.posture.push_back({c.joint, c.angleDeg, c.correspondences});
    report.iterations += posture.passes;
  } else {
    STATION_TRY(fitLengths());
  }
  report.postureMs = msSince(t0);
  t0 = std::chrono::steady_clock::now();
  if (options.fitHead) {
    STATION_ASSIGN_OR_RETURN(const HeadFitResult head, fitHead(generic, index, options, fitted));
    report.headTranslation = head.translation;
    report.headScale = head.scale;
    report.headRotationDeg = head.rotationDeg;
    report.iterations += head.iterations;
  }
  report.headMs = msSince(t0);
  if (options.bustRow) {
    STATION_ASSIGN_OR_RETURN(const BustRowResult bust, placeBustRow(generic, index, options, fitted));
    report.bustLevel = bust.level;
    report.bustRow = bust.row;
    report.bustRowMoved = bust.moved;
  }
  t0 = std::chrono::steady_clock::now();
  STATION_ASSIGN_OR_RETURN(const ProjectionResult proj,
                           projectToScan(generic, index, options, fitted,
                                         options.keepUnscannedCrown ? std::span<const Vec3>(photoCapture)
                                                                    : std::span<const Vec3>()));
  report.projectMs = msSince(t0);
  report.iterations += proj.rounds;
  const double n = static_cast<double>(fitted.provenance.size());
  report.scanVertices = proj.scan;
  report.photoVertices = proj.photo;
  report.blendedVertices = proj.blended;
  report.featureVertices = proj.feature;
  report.scanShare = proj.scan / n;
  report.photoShare = proj.photo / n;
  report.blendedShare = proj.blended / n;
  report.featureShare = proj.feature / n;
  report.refusedNoHit = proj.refusedNoHit;
  report.refusedNormal = proj.refusedNormal;
  report.refusedConfidence = proj.refusedConfidence;
  report.refusedSegment = proj.refusedSegment;
  report.refusedStep = proj.refusedStep;
  report.relanded = static_cast<std::size_t>(proj.relanded);
  absStats(fitted.scanDistance, report.scanDistanceMean, report.scanDistanceP95);
  if (report.scanShare < 0.5)
    report.warnings.push_back("only " + std::to_string(static_cast<int>(100 * report.scanShare)) +
                              "% of the skin landed on the scan: the scan has large holes or the photo clone "
                              "is far from it");
  report.totalMs = msSince(start);
  return report;
}

std::string refineReportJson(const RefineReport& r) {
  nlohmann::json j;
  j["shares"] = {{"scan", r.scanShare},
                 {"photo", r.photoShare},
                 {"blended", r.blendedShare},
                 {"feature", r.featureShare}};
  j["refused"] = {{"no_hit", r.refusedNoHit},
                  {"normal", r.refusedNormal},
                  {"confidence", r.refusedConfidence},
                  {"segment", r.refusedSegment},
                  {"step", r.refusedStep}};
  j["relanded"] = r.relanded;
  j["scan_distance_m"] = {{"mean", r.scanDistanceMean}, {"p95", r.scanDistanceP95}};
  j["initial_distance_m"] = {{"mean", r.initialDistanceMean}, {"p95", r.initialDistanceP95}};
  j["align"] = {{"scale", r.alignScale},
                {"translation_m", {r.alignTranslation.x(), r.alignTranslation.y(), r.alignTranslation.z()}},
                {"rotation_deg", r.alignRotationDeg}};
  j["posture_max_change_deg"] = r.postureMaxChangeDeg;
  nlohmann::json posture = nlohmann::json::array();
  for (const RefineReport::PostureJoint& c : r.posture)
    posture.push_back({{"joint", c.joint}, {"deg", c.angleDeg}, {"pairs", c.correspondences}});
  j["posture"] = posture;
  nlohmann::json lengths = nlohmann::json::array();
  for (const RefineReport::Length& l : r.lengths)
    lengths.push_back({{"joint", l.joint}, {"scale", l.scale}, {"scan_points", l.scanPoints}});
  j["lengths"] = lengths;
  j["bust_row"] = {
      {"level_m", std::isfinite(r.bustLevel) ? nlohmann::json(r.bustLevel) : nlohmann::json(nullptr)},
      {"row", r.bustRow},
      {"moved_m", r.bustRowMoved}};
  j["head"] = {{"translation_m", {r.headTranslation.x(), r.headTranslation.y(), r.headTranslation.z()}},
               {"scale", {r.headScale.x(), r.headScale.y(), r.headScale.z()}},
               {"rotation_deg", r.headRotationDeg}};
  j["iterations"] = r.iterations;
  j["ms"] = {{"index", r.indexMs},     {"align", r.alignMs}, {"posture", r.postureMs},
             {"lengths", r.lengthsMs}, {"head", r.headMs},   {"project", r.projectMs},
             {"total", r.totalMs}};
  j["warnings"] = r.warnings;
  return j.dump(2);
}

}  // namespace station::refine
