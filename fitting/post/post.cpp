// postProcess: seams, contours, shoulder, floor contact and joint correction in order, with a report.
#include "fitting/post/post.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>

#include "fitting/hanim/hanim.h"
#include "fitting/post/post_internal.h"
#include "fitting/refine/scan_index.h"

namespace station::post {

double seamGap(const body::GenericBody& generic, std::span<const Vec3> positions, std::size_t* mismatches) {
  double gap = 0;
  std::size_t bad = 0;
  for (const body::SeamPair& s : generic.seams) {
    const std::uint32_t a = generic.segments[s.segmentA].vertices[s.localA];
    const std::uint32_t b = generic.segments[s.segmentB].vertices[s.localB];
    if (a != s.vertex || b != s.vertex) ++bad;
    if (a < positions.size() && b < positions.size())
      gap = std::max(gap, (positions[a] - positions[b]).norm());
  }
  if (mismatches != nullptr) *mismatches = bad;
  return gap;
}

Result<PostReport> postProcess(const body::GenericBody& generic, const Mesh* scan,
                               avatar::FittedBody& fitted) {
  return postProcess(generic, scan, PostOptions{}, fitted);
}

Result<PostReport> postProcess(const body::GenericBody& generic, const Mesh* scan, const PostOptions& options,
                               avatar::FittedBody& fitted) {
  if (scan == nullptr || !options.projectContours)
    return postProcess(generic, static_cast<const refine::ScanIndex*>(nullptr), options, fitted);
  STATION_ASSIGN_OR_RETURN(const refine::ScanIndex index, refine::buildScanIndex(*scan, {}));
  return postProcess(generic, &index, options, fitted);
}

Result<PostReport> postProcess(const body::GenericBody& generic, std::nullptr_t, const PostOptions& options,
                               avatar::FittedBody& fitted) {
  return postProcess(generic, static_cast<const refine::ScanIndex*>(nullptr), options, fitted);
}

Result<PostReport> postProcess(const body::GenericBody& generic, const refine::ScanIndex* scan,
                               const PostOptions& options, avatar::FittedBody& fitted) {
  const auto start = std::chrono::steady_clock::now();
  STATION_TRY(avatar::checkFitted(generic, fitted));
  PostReport report;
  STATION_ASSIGN_OR_RETURN(std::vector<Vec3> capture, avatar::capturePositions(generic, fitted));
  report.seamPairs = generic.seams.size();
  if (options.reorderContours) {
    detail::reorderContours(generic, capture, report);
  } else {
    report.contoursCrossingAfter = countCrossingContours(generic, capture);
  }
  if (scan != nullptr && options.projectContours) {
    if (scan->mesh == nullptr || scan->caster.triangleCount() != scan->mesh->triangles.size())
      return Error(ErrorCode::kInvalidArgument,
                   "post: the scan index is empty or does not match its mesh; build it with buildScanIndex");
    STATION_TRY(detail::projectContours(generic, *scan, options, fitted.provenance, capture, report));
  }
  if (scan != nullptr && options.straddleScan)
    detail::straddleScan(generic, *scan, options, fitted.provenance, capture, report);
  if (options.shoulderSpline) detail::shoulderSpline(generic, options, fitted.provenance, capture, report);
  if (options.floorContact) detail::liftOntoFloor(options, capture, report);
  if (options.relaxCrowding) STATION_TRY(detail::relaxCrowding(generic, options, fitted, capture, report));
  // No step may fold the skin: where a triangle (in the default pose) turned against the generic body's
  // orientation while it did not before post-processing, its corners and their neighbours go back where
  // they were; if folds remain after a few passes every vertex goes back.
  {
    STATION_ASSIGN_OR_RETURN(const std::vector<Vec3> before, avatar::capturePositions(generic, fitted));
    const auto nb = refine::vertexNeighbours(before.size(), generic.skin.triangles);
    auto folds = [&](const std::vector<Vec3>& cap, std::vector<std::uint8_t>& folded) -> Result<std::size_t> {
      STATION_ASSIGN_OR_RETURN(const std::vector<Vec3> restNow,
                               avatar::restFromCapture(generic, fitted, cap));
      folded = turnedTriangles(generic.skin.triangles, generic.skin.positions, restNow);
      return static_cast<std::size_t>(std::count(folded.begin(), folded.end(), 1));
    };
    std::vector<std::uint8_t> foldedBefore, foldedNow;
    STATION_ASSIGN_OR_RETURN(const std::size_t initial, folds(before, foldedBefore));
    (void)initial;
    for (int pass = 0;; ++pass) {
      STATION_ASSIGN_OR_RETURN(const std::size_t count, folds(capture, foldedNow));
      std::size_t fresh = 0;
      for (std::size_t t = 0; t < foldedNow.size(); ++t) {
        if (!foldedNow[t] || foldedBefore[t]) continue;
        ++fresh;
        for (int k = 0; k < 3; ++k) {
          const std::uint32_t v = generic.skin.triangles[t][k];
          capture[v] = before[v];
          for (std::uint32_t u : nb[v])
            capture[u] = before[u];
        }
      }
      (void)count;
      report.foldsUndone += fresh;
      if (fresh == 0) break;
      if (pass == 6) {
        capture = before;
        report.warnings.push_back("post-processing folded the skin; contour/shoulder changes were undone");
        break;
      }
    }
  }
  STATION_ASSIGN_OR_RETURN(std::vector<Vec3> rest, avatar::restFromCapture(generic, fitted, capture));
  fitted.restPositions = std::move(rest);
  if (options.elbowRings) STATION_TRY(detail::elbowRingsOntoBend(generic, fitted, report));
  if (options.correctJoints) {
    for (const char* name : {"l_elbow", "r_elbow", "l_knee", "r_knee"}) {
      const int joint = *hanim::jointIndex(name);
      STATION_ASSIGN_OR_RETURN(const std::vector<Vec3> centres, avatar::captureJointCentres(fitted));
      STATION_ASSIGN_OR_RETURN(const Vec3 target, jointContourCentre(generic, fitted, joint));
      STATION_ASSIGN_OR_RETURN(const double drift, moveJointCentre(generic, fitted, joint, target));
      report.joints.push_back({name, (target - centres[joint]).norm()});
      report.skinDriftMax = std::max(report.skinDriftMax, drift);
    }
  }
  // Last: no triangle of the default-pose skin (what every export carries) faces the wrong way, whichever
  // stage (photo-cloning, refinement, the joint moves above) turned it.
  if (options.untangleRest) detail::untangleRest(generic, fitted.restPositions, report);
  if (options.untangleMotion) STATION_TRY(detail::untangleInMotion(generic, fitted, report));
  // The crotch after the untangling, which smoothed it up again when it ran before (female_average +3.2 mm);
  // kept only if no default-pose triangle turns over for it.
  if (scan != nullptr && options.crotchContact) {
    STATION_ASSIGN_OR_RETURN(std::vector<Vec3> moved, avatar::capturePositions(generic, fitted));
    detail::crotchOntoScan(generic, *scan, options, fitted, moved, report);
    if (report.crotchVerticesMoved > 0) {
      STATION_ASSIGN_OR_RETURN(std::vector<Vec3> movedRest, avatar::restFromCapture(generic, fitted, moved));
      const auto turned = [&](const std::vector<Vec3>& r) {
        const std::vector<std::uint8_t> t =
            turnedTriangles(generic.skin.triangles, generic.skin.positions, r);
        return std::count(t.begin(), t.end(), std::uint8_t{1});
      };
      if (turned(movedRest) <= turned(fitted.restPositions)) {
        fitted.restPositions = std::move(movedRest);
      } else {
        report.crotchAboveScanAfter = report.crotchAboveScanBefore;
        report.crotchVerticesMoved = 0;
        report.warnings.push_back("the crotch was not moved onto the scan's: it would turn skin over");
      }
    }
  }
  STATION_ASSIGN_OR_RETURN(const std::vector<Vec3> after, avatar::capturePositions(generic, fitted));
  report.seamGapMax = std::max(seamGap(generic, after, &report.seamMismatches),
                               seamGap(generic, fitted.restPositions, nullptr));
  if (report.seamGapMax > 0 || report.seamMismatches > 0)
    report.warnings.push_back("seams are not stuck: the skin is not welded (generic body version mismatch?)");
  if (report.contoursCrossingAfter > 0)
    report.warnings.push_back(std::to_string(report.contoursCrossingAfter) +
                              " contours still cross themselves after reordering");
  report.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return report;
}

std::string postReportJson(const PostReport& r) {
  nlohmann::json j;
  j["seams"] = {{"pairs", r.seamPairs}, {"gap_max_m", r.seamGapMax}, {"mismatches", r.seamMismatches}};
  j["contours"] = {{"checked", r.contoursChecked},     {"crossing_before", r.contoursCrossingBefore},
                   {"reordered", r.contoursReordered}, {"crossing_after", r.contoursCrossingAfter},
                   {"projected", r.contoursProjected}, {"vertices_reprojected", r.verticesReprojected}};
  j["straddle"] = {{"vertices", r.verticesStraddled}, {"mean_offset_m", r.straddleMeanOffset}};
  j["crowding"] = {{"triangles_before", r.crowdedBefore},
                   {"triangles_after", r.crowdedAfter},
                   {"vertices_relaxed", r.crowdedVerticesRelaxed}};
  j["shoulder"] = {{"vertices_moved", r.shoulderVerticesMoved}, {"max_move_m", r.shoulderMaxMove}};
  nlohmann::json elbows = nlohmann::json::array();
  for (const auto& [joint, moved] : r.elbowMoves)
    elbows.push_back({{"joint", joint}, {"moved_m", moved}});
  j["elbow_rings"] = elbows;
  auto finiteOrNull = [](double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); };
  j["crotch"] = {{"scan_height_m", finiteOrNull(r.crotchScanHeight)},
                 {"above_scan_before_m", finiteOrNull(r.crotchAboveScanBefore)},
                 {"above_scan_after_m", finiteOrNull(r.crotchAboveScanAfter)},
                 {"vertices_moved", r.crotchVerticesMoved}};
  j["floor"] = {{"vertices_lifted", r.floorVerticesLifted}, {"max_lift_m", r.floorMaxLift}};
  nlohmann::json joints = nlohmann::json::array();
  for (const auto& m : r.joints)
    joints.push_back({{"joint", m.joint}, {"moved_m", m.moved}});
  j["joints"] = joints;
  j["folds_undone"] = r.foldsUndone;
  j["rest_folds"] = {{"before", r.restFoldsBefore},
                     {"after", r.restFoldsAfter},
                     {"vertices_untangled", r.restVerticesUntangled}};
  j["motion_folds"] = {{"before", r.motionFoldsBefore},
                       {"after", r.motionFoldsAfter},
                       {"vertices_untangled", r.motionVerticesUntangled}};
  j["skin_drift_max_m"] = r.skinDriftMax;
  j["ms"] = r.ms;
  j["warnings"] = r.warnings;
  return j.dump(2);
}

}  // namespace station::post
