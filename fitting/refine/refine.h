#pragma once
// Range refinement of a photo-cloned body (paper §2.2, DESIGN §7.2): align the body to the scan (scale +
// translation, then rigid point-to-plane ICP), correct the posture (shoulder, elbow, hip, knee and spine
// rotations fitted to the scan), fit the head as a whole (translation, per-axis scale, turn), then move
// every vertex along its normal to the nearest scan hit in either direction, gated by distance, normal
// agreement, scan confidence and body segment. Refused vertices keep
// the photo-cloned shape and receive a displacement diffused smoothly from their accepted neighbours.
// Feature-superior regions (face features, hands, feet) keep the photo shape unless the scan is reliable.

#include <limits>
#include <span>
#include <string>
#include <vector>

#include "core/config.h"
#include "core/mesh.h"
#include "core/result.h"
#include "fitting/avatar/avatar.h"
#include "fitting/body/generic_body.h"
#include "fitting/refine/scan_index.h"

namespace station::refine {

// Everything that steers refinement. Defaults are what the quality benchmark runs.
struct RefineOptions {
  bool enabled = true;  // false: refineToScan only validates its inputs and records scan distances
  // Alignment.
  int similarityIterations = 6;    // scale + translation ICP rounds (point-to-plane; 2 translation-only)
  int rigidIterations = 6;         // rigid point-to-plane ICP rounds
  double alignMaxDistance = 0.10;  // correspondences farther than this are ignored while aligning (m)
  double alignMinScale = 0.995;    // the similarity step never scales below this ... (the photo clone's
  double alignMaxScale = 1.005;    // ... or above this  stature is trusted within 0.5 %: a wider range lets
                                   // a shoulder line that sits too high shrink the whole body)
  // Posture.
  bool correctPosture = true;        // fit shoulder/elbow/hip/knee/spine rotations to the scan
  int postureIterations = 3;         // passes over the joint chain
  double postureMaxDistance = 0.08;  // posture correspondences farther than this are ignored (m)
  double postureMaxAngleDeg = 30.0;  // largest correction of one joint in one pass (degrees)
  // Hands and feet (wrists, ankles, toes, every finger and thumb joint): after the passes over the whole
  // chain, more passes over them alone, and a wider normal gate than the limbs' 60 degrees (a straight
  // generic finger meets its curled scan at 30-60 degrees). Whole chain, six bodies: hand p95 42 -> 21 mm,
  // foot 16 -> 10 mm, truth -> avatar p95 22 -> 18 mm (tools/bench_chain.py).
  int extremityPosturePasses = 4;                 // passes over the hands and feet alone (0 = none)
  double extremityPostureMaxNormalAngleDeg = 72;  // largest scan/skin normal angle of a hand/foot pair
  // Hand lengths (after the passes over the whole chain, before those over the hands and feet alone): each
  // hand stretched or shortened along its axis until its fingertips reach as far as the scan's (a hand too
  // long otherwise curls its fingers to fit). Whole chain, six bodies: hand p95 8-50 -> 8-17 mm, holes
  // p95 11-25 -> 11-13 mm (tools/bench_chain.py).
  bool fitHandLengths = true;
  double handLengthMaxChange = 0.3;  // the stretch stays within 1 +- this
  // Head fit (after posture): the head translated, scaled per axis and turned onto the scan.
  // Off by default: in whole sessions the photo clone's head is already within ~1 cm and the scan lacks the
  // top and back of the head (dark hair), and this fit then slid and squashed it (head p95 4-14 mm without,
  // 23-33 mm with; tools/bench_chain.py). It helps a start whose head is far off (bench_refine --fit-head).
  bool fitHead = false;          // fit the head as a whole before projecting
  int headIterations = 12;       // trimmed point-to-plane rounds
  double headMinScale = 0.8;     // the head's scale along each of its axes stays within ...
  double headMaxScale = 1.2;     // ... these bounds
  double headStayWeight = 0.25;  // weight of "stay" residuals of head skin no scan point is found for
  // Skull skin no scan hit reaches (hair) keeps the start's (the photo clone's) world place rather than
  // following alignment and the neck's posture: photos and range heads share one calibrated frame, and the
  // photo silhouettes saw the crown. Whole chain: stature error -8..+1 -> -1..+1 mm, head p95 5-11 -> 5-9 mm.
  // Turn it off when the start is not a photo clone (e.g. the generic body scaled to a stature).
  bool keepUnscannedCrown = true;
  // The torso ring nearest the scan's bust level moves onto it before projection (placeBustRow, stages.h):
  // a bust between two rings was cut flat by the triangles between them (chest girth 4-15 mm short on the
  // female bodies).
  bool bustRow = true;
  // Projection gates.
  double maxDistance = 0.04;        // a scan hit farther along the normal than this is refused (m)
  double maxNormalAngleDeg = 60.0;  // refused when the scan normal differs more from the vertex normal
  double minConfidence = 0.3;       // refused when the scan confidence at the hit is lower, [0, 1]
  double maxStep = 0.012;           // refused when the displacement differs from its accepted
                                    // neighbours' median by more than this (misprojection spike, m)
  // Feature-superior regions (body::isFeatureSuperior) accept a hit only when the scan is reliable there.
  double featureMinConfidence = 0.9;  // scan confidence needed in feature regions, [0, 1]
  double featureMaxDistance = 0.004;  // largest move of a feature vertex onto the scan (m)
  // Hands and feet (feature-superior too) take the scan shape where it is reliable: confident, normals
  // agreeing closely and the hit on the vertex's own (or a neighbouring) segment; face features keep the
  // stricter feature gates above.
  double extremityMinConfidence = 0.8;     // scan confidence needed on hands and feet, [0, 1]
  double extremityMaxDistance = 0.015;     // largest move of a hand or foot vertex onto the scan (m)
  double extremityMaxNormalAngleDeg = 35;  // largest scan/vertex normal angle on hands and feet (degrees)
  // Rounds and smoothing.
  int projectionRounds = 4;         // project, smooth, project again (4: reaches skin > maxDistance off)
  int smoothingIterations = 3;      // Laplacian smoothing passes of the skin between rounds
  double smoothingWeight = 0.5;     // step of each Laplacian pass towards the neighbour mean, (0, 1]
  int blendIterations = 300;        // Gauss-Seidel passes diffusing displacement into refused vertices
  int displacementSmoothing = 0;    // passes averaging accepted displacements after the last round (0: the
                                    // averaged vectors leave the scan where the displacement turns, e.g.
                                    // 7-20 mm on the shoulder tops; the noise it removed was ~1 mm)
  double blendedThreshold = 0.001;  // a refused vertex moved more than this is "blended", else "photo" (m)
  // After the folds are resolved, skin the untangling moved (and spikes) lands on the scan again along its
  // normal where that lies this close and folds nothing.
  int relandPasses = 2;          // re-landing passes (0 = off)
  double relandDistance = 0.03;  // largest re-landing move (m)
};

// The refinement keys, under "fitting.refine." (enabled, gates, iterations, smoothing).
ConfigSchema refineConfigSchema();
// Reads the options from a config validated against a schema that merged refineConfigSchema().
Result<RefineOptions> refineOptionsFromConfig(const Config& config);
// Checks ranges and consistency of options (the error names the field and the allowed range).
Status checkRefineOptions(const RefineOptions& options);

// What refinement did.
struct RefineReport {
  // Share of vertices per provenance after refinement, [0, 1] each.
  double scanShare = 0, photoShare = 0, blendedShare = 0, featureShare = 0;
  std::size_t scanVertices = 0, photoVertices = 0, blendedVertices = 0, featureVertices = 0;
  // Refused-hit reasons of the last projection round (vertex counts).
  std::size_t refusedNoHit = 0, refusedNormal = 0, refusedConfidence = 0, refusedSegment = 0, refusedStep = 0;
  std::size_t relanded = 0;  // vertices landed on the scan again after the folds were resolved
  // |scanDistance| over vertices with a hit after refinement (m).
  double scanDistanceMean = 0, scanDistanceP95 = 0;
  // Before refinement (photo-cloned body after nothing): the same statistic, for the report.
  double initialDistanceMean = 0, initialDistanceP95 = 0;
  double alignScale = 1.0;               // uniform scale applied by alignment
  Vec3 alignTranslation = Vec3::Zero();  // translation applied by alignment (m)
  double alignRotationDeg = 0;           // rotation angle of the rigid step (degrees)
  double postureMaxChangeDeg = 0;        // largest joint rotation change made by posture correction
  // Posture correction per corrected joint: H-Anim joint name, total rotation change (degrees) and the scan
  // pairs its last pass used (0: not enough reliable scan there, the joint kept its photo-cloned rotation).
  struct PostureJoint {
    std::string joint;
    double angleDeg = 0;
    std::size_t correspondences = 0;
  };
  std::vector<PostureJoint> posture;
  // Hand length fit per hand: wrist joint, stretch, scan points used (0 or few: left alone).
  struct Length {
    std::string joint;
    double scale = 1.0;
    std::size_t scanPoints = 0;
  };
  std::vector<Length> lengths;
  Vec3 headTranslation = Vec3::Zero();  // head fit: translation of the head centre (m)
  Vec3 headScale = Vec3::Ones();        // head fit: scale along the skull's x, y, z axes
  double headRotationDeg = 0;           // head fit: turn of the skull joint (degrees)
  double bustLevel = std::numeric_limits<double>::quiet_NaN();  // the scan's bust level (m), NaN: none
  int bustRow = -1;         // the torso ring moved onto it (0 = l1's lowest), -1: none
  double bustRowMoved = 0;  // how far that ring moved (m, + up)
  int iterations = 0;       // ICP + posture + projection rounds run
  double indexMs = 0, alignMs = 0, postureMs = 0, lengthsMs = 0, headMs = 0, projectMs = 0,
         totalMs = 0;  // (ms; posture includes the hand passes after the length fit, lengths is that fit)
  std::vector<std::string> warnings;  // things the operator should know (low coverage, ...)
};

// Refines `fitted` (photo-cloned, in its capture pose) onto `scan` (world frame, metres, outward
// triangles) with `confidence` per scan vertex in [0, 1] (empty = all 1). Updates the pose (alignment and
// posture), restPositions (via exact inverse skinning of the refined capture skin), provenance and
// scanDistance (signed distance along the final normal to the scan, NaN where no hit within
// maxDistance). Errors: empty scan, confidence of the wrong size, invalid options or fitted body.
Result<RefineReport> refineToScan(const body::GenericBody& generic, const Mesh& scan,
                                  std::span<const float> confidence, const RefineOptions& options,
                                  avatar::FittedBody& fitted);
// Same on a prepared scan index (buildScanIndex), so the caller can share one index with post-processing
// instead of building the scan's acceleration structure twice. report.indexMs is 0 here.
Result<RefineReport> refineToScan(const body::GenericBody& generic, const ScanIndex& scan,
                                  const RefineOptions& options, avatar::FittedBody& fitted);

// The report as JSON text (for report.json).
std::string refineReportJson(const RefineReport& report);

}  // namespace station::refine
