#pragma once
// Post-processing of a refined body (paper §2.3, DESIGN §7.3): seams stuck, contour points reordered to
// the generic orientation, contours projected onto their plane and re-projected onto the scan, the
// shoulder rebuilt with a Hermite spline where projection went wrong, and the elbow and knee joint centres
// moved to the centre of their contour with P' = P M M'^-1 so the skin does not move. The visitor stands
// on the floor: skin that sank below it (unseen soles) is lifted onto it; the crotch goes onto the scan's
// (down or up) where the skin's sparse midline could not follow it.

#include <cstddef>
#include <limits>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "core/mesh.h"
#include "core/result.h"
#include "fitting/avatar/avatar.h"
#include "fitting/body/generic_body.h"
#include "fitting/refine/scan_index.h"

namespace station::post {

// What post-processing does; defaults are what the station runs.
struct PostOptions {
  bool reorderContours = true;  // fix contours whose points cross themselves (angle order about centre)
  bool projectContours = true;  // project scan contours onto their plane, then onto the scan again
  double reprojectMaxDistance = 0.01;  // re-projection accepts scan hits up to this far along the normal (m)
  double reprojectMaxAngleDeg = 60;    // ... and within this angle of the vertex normal (degrees)
  bool straddleScan = true;  // scan-landed vertices offset so their triangles lie on the scan on average
  double straddleMaxOffset = 0.0015;  // ... by at most this much along the normal (m)
  bool shoulderSpline = true;         // rebuild the shoulder top with Hermite splines
  double shoulderTolerance = 0.012;   // shoulder vertices farther than this from the spline move onto it (m)
  bool relaxCrowding = true;          // even out skin fitting squeezed into slivers, along the surface
  double crowdedAltitude = 0.002;     // ... triangles lower than this (m) where the generic's are twice that
  bool elbowRings = true;     // each elbow ring slid along the arm onto the arm's bend (fitting/measure's
                              // elbow landmark), before the joints move to their contour's centre
  bool correctJoints = true;  // elbows and knees to the centre of their contour
  bool floorContact = true;   // no skin below the floor: soles that sank under it are lifted onto it
  bool crotchContact = true;  // the avatar's crotch (saddle between the thighs) onto the scan's
  double crotchMaxLowering = 0.02;  // ... down when it stands at most this far above it (m)
  double crotchMaxRaising = 0.012;  // ... or up onto it from at most this far below (m)
  double floorHeight = 0;           // the standing surface's height in the capture (world) frame (m)
  bool untangleRest = true;         // straighten default-pose triangles turned over against the generic's
  bool untangleMotion = true;       // straighten triangles only the avatar folds in the built-in walk
};

// What post-processing found and did.
struct PostReport {
  std::size_t seamPairs = 0;        // seam table entries checked
  double seamGapMax = 0;            // largest distance between coincident seam vertices (m); 0 when welded
  std::size_t seamMismatches = 0;   // seam entries naming different flat vertices (0 for the welded skin)
  std::size_t contoursChecked = 0;  // contours tested for self-crossing
  std::size_t contoursCrossingBefore = 0;
  std::size_t contoursReordered = 0;  // crossing contours fixed by reordering
  std::size_t contoursCrossingAfter = 0;
  std::size_t contoursProjected = 0;    // contours projected onto their plane
  std::size_t verticesReprojected = 0;  // vertices landed on the scan again after the plane projection
  std::size_t verticesStraddled = 0;    // scan vertices offset so their triangles straddle the scan
  double straddleMeanOffset = 0;        // their mean offset along the normal (m; positive = outwards)
  std::size_t crowdedBefore = 0;        // crowded triangles (relaxCrowding) before and after
  std::size_t crowdedAfter = 0;
  std::size_t crowdedVerticesRelaxed = 0;  // vertices moved along the skin to even them out
  // Per arm (l_elbow, r_elbow): how far along the arm the elbow ring slid onto the bend (m, + towards the
  // wrist; 0 when the bend was within 5 mm, farther than 8 cm or not found).
  std::vector<std::pair<std::string, double>> elbowMoves;
  std::size_t shoulderVerticesMoved = 0;
  double shoulderMaxMove = 0;                                          // m
  double crotchScanHeight = std::numeric_limits<double>::quiet_NaN();  // the scan's crotch (m; NaN: none)
  double crotchAboveScanBefore = std::numeric_limits<double>::quiet_NaN();  // avatar's crotch above it (m)
  double crotchAboveScanAfter = std::numeric_limits<double>::quiet_NaN();
  std::size_t crotchVerticesMoved = 0;
  std::size_t floorVerticesLifted = 0;  // vertices that were below the floor, now on it
  double floorMaxLift = 0;              // deepest of them (m)
  struct JointMove {
    std::string joint;  // H-Anim name
    double moved = 0;   // distance the capture centre moved (m)
  };
  std::vector<JointMove> joints;            // l/r_elbow, l/r_knee
  std::size_t restFoldsBefore = 0;          // default-pose triangles turned against the generic's, before ...
  std::size_t restFoldsAfter = 0;           // ... and after untangling (0 unless a warning says otherwise)
  std::size_t restVerticesUntangled = 0;    // vertices the untangling moved
  std::size_t motionFoldsBefore = 0;        // most triangles only the avatar folds in a frame of the walk ...
  std::size_t motionFoldsAfter = 0;         // ... after untangling in motion
  std::size_t motionVerticesUntangled = 0;  // vertices that untangling moved
  std::size_t foldsUndone = 0;              // triangles a step would have flipped (their corners reverted)
  double skinDriftMax = 0;                  // largest skin movement caused by the joint moves (m), ~1e-12
  double ms = 0;                            // time taken
  std::vector<std::string> warnings;
};

// Runs every step with default options. `scan` may be null: then contours are not re-projected (and not
// projected onto their plane, which would pull them off the surface).
Result<PostReport> postProcess(const body::GenericBody& generic, const Mesh* scan,
                               avatar::FittedBody& fitted);
// Same with explicit options.
Result<PostReport> postProcess(const body::GenericBody& generic, const Mesh* scan, const PostOptions& options,
                               avatar::FittedBody& fitted);
// Same on a prepared scan index (refine::buildScanIndex; may be null), e.g. the one refinement used, so
// the scan's acceleration structure is built once per session.
Result<PostReport> postProcess(const body::GenericBody& generic, const refine::ScanIndex* scan,
                               const PostOptions& options, avatar::FittedBody& fitted);
// No scan (keeps postProcess(generic, nullptr, options, fitted) unambiguous).
Result<PostReport> postProcess(const body::GenericBody& generic, std::nullptr_t, const PostOptions& options,
                               avatar::FittedBody& fitted);

// Largest distance between the two copies of every seam pair for these positions (m), and the number of
// pairs whose local indices do not name the pair's flat vertex.
double seamGap(const body::GenericBody& generic, std::span<const Vec3> positions,
               std::size_t* mismatches = nullptr);

// True when the closed polygon `ring`, projected onto its best-fit plane, crosses itself.
bool contourSelfCrosses(std::span<const Vec3> ring);
// Number of contours (over every segment) that cross themselves for these positions.
std::size_t countCrossingContours(const body::GenericBody& generic, std::span<const Vec3> positions);

// Moves a joint's capture-pose centre to `captureCentre` (world) keeping every other joint centre and the
// whole capture skin where they are: rest centres are recomputed and rest positions re-derived by exact
// inverse skinning (the paper's P' = P M M'^-1). Returns the largest skin movement (m).
Result<double> moveJointCentre(const body::GenericBody& generic, avatar::FittedBody& fitted, int joint,
                               const Vec3& captureCentre);

// Mean of the capture positions of a joint's boundary contour (its segment's first contour), world frame.
Result<Vec3> jointContourCentre(const body::GenericBody& generic, const avatar::FittedBody& fitted,
                                int joint);

// The report as JSON text.
std::string postReportJson(const PostReport& report);

}  // namespace station::post
