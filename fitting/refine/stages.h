#pragma once
// The three refinement stages, callable one by one (refineToScan runs them in order): alignment, posture
// correction and projection. Each works on the fitted body's capture pose and updates it in place.

#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "fitting/avatar/avatar.h"
#include "fitting/body/generic_body.h"
#include "fitting/refine/refine.h"
#include "fitting/refine/scan_index.h"

namespace station::refine {

// What alignment found.
struct AlignResult {
  double scale = 1.0;               // uniform scale about the world origin
  Vec3 translation = Vec3::Zero();  // total translation (m)
  double rotationDeg = 0;           // angle of the total rigid rotation (degrees)
  int iterations = 0;               // ICP rounds run
  double meanDistance = 0;          // mean correspondence distance after the last round (m)
  std::size_t correspondences = 0;  // pairs used in the last round
};
// Scale + translation ICP (point-to-point), then rigid point-to-plane ICP, on surface-superior vertices.
// Changes restPositions/restJointCentres (scale) and the pose (root rotation and translation).
Result<AlignResult> alignToScan(const body::GenericBody& generic, const ScanIndex& scan,
                                const RefineOptions& options, avatar::FittedBody& fitted);

// The directions refinement casts its rays along: the vertex normals, except where the skin is crumpled (a
// normal more than 15 degrees off the normals around it, averaged over three rings of triangles), which takes
// that average. Crumpled skin's own normals point every way (MakeHuman female_heavy's skin under the chin:
// 40-70 degrees apart between neighbours), its rays missed the scan or failed the normal gate, so the
// crumple stayed 1-2 cm off it; on smooth skin nothing changes.
std::vector<Vec3f> rayNormals(const Mesh& mesh);

// The bust level of a scan (m, world height), the bust points' (ISO 8559-1's bust girth passes over them):
// between 10 % and 45 % of the way from the shoulder joints down to the hip joints (fitting/measure's chest
// range), the 5 mm level where the torso's front (the largest z of the scan points within 0.75 of half the
// shoulders' distance of the body's middle, confidence at least minConfidence) stands most forward, refined
// by a parabola through it and the levels beside it. NaN when no scan point is there.
double scanBustLevel(const ScanIndex& scan, const Vec3& leftShoulder, const Vec3& rightShoulder,
                     const Vec3& midHip, double minConfidence);

// What placeBustRow did.
struct BustRowResult {
  double level = std::numeric_limits<double>::quiet_NaN();  // the scan's bust level (m), NaN: not found
  int row = -1;      // the torso row moved (0 = l1's lowest ring), -1: none moved
  double moved = 0;  // how far it moved (m, + up)
};
// Moves the torso ring (48-point rows from the waist to the chest) nearest the scan's bust level onto it:
// the skin's rows lie 2-2.5 cm apart, and a bust between two rows was cut by the triangles between them
// (MakeHuman female_heavy: the avatar 6-7 mm inside the bust points, its chest girth 15 mm short against
// 2-5 mm at the rows' own levels). The ring slides along its columns' edges (body::slideRingToHeight, at
// most 45 % of the way to the next ring), so the skin keeps its surface and only its sampling changes; the
// rest shape follows. Run before projection, which then lands the ring on the bust.
Result<BustRowResult> placeBustRow(const body::GenericBody& generic, const ScanIndex& scan,
                                   const RefineOptions& options, avatar::FittedBody& fitted);

// Applies p -> scale * p (about the world origin) to a fitted body's capture skin: scales rest positions,
// rest joint centres and the root translation.
void scaleFitted(avatar::FittedBody& fitted, double scale);
// Applies the rigid motion p -> rotation * p + translation to the capture skin (root rotation/translation).
void moveFitted(avatar::FittedBody& fitted, const Eigen::Matrix3d& rotation, const Vec3& translation);

// What posture correction changed.
struct PostureResult {
  struct Change {
    std::string joint;                // H-Anim joint name
    double angleDeg = 0;              // total rotation change over all passes (degrees)
    std::size_t correspondences = 0;  // pairs used in the last pass
  };
  std::vector<Change>
      changes;  // spine, neck (vc4, then vc2 last), shoulders, elbows, hips, knees, hands, feet
  double maxChangeDeg = 0;
  int passes = 0;
};
// Rotates vl5 (spine), vc4 (neck + head, a few degrees per pass, 60 % of each turned at vc2), l/r_shoulder,
// l/r_elbow, l/r_hip, l/r_knee, then the hands and feet (wrist, ankle, midtarsal, and thumb1-3 and
// index/middle/ring/pinky 1-3 phalanx by phalanx) about their capture centres so the vertices their bone
// moves (weight >= 0.7) fit the scan (point-to-plane, damped against twist). The hands and feet get
// extremityPosturePasses more passes of their own. afterChain (optional) runs between the passes over the
// whole chain and those over the hands and feet (refineToScan fits the hand lengths there).
Result<PostureResult> correctPosture(const body::GenericBody& generic, const ScanIndex& scan,
                                     const RefineOptions& options, avatar::FittedBody& fitted,
                                     const std::function<Status()>& afterChain = {});

// What the head fit changed.
struct HeadFitResult {
  Vec3 translation = Vec3::Zero();  // total translation of the head centre (capture frame, m)
  Vec3 scale = Vec3::Ones();        // total scale along the skull's x (left), y (up), z (forward) axes
  double rotationDeg = 0;           // sum of the per-iteration turns of the skull joint (degrees)
  int iterations = 0;
  std::size_t correspondences = 0;  // trimmed pairs of the last iteration
  double meanDistanceBefore = 0;    // mean trimmed pair distance in the first / last iteration (m)
  double meanDistanceAfter = 0;
};
// Fits the head (vertices the skull joint dominates) to the scan as a whole: translation, scale along the
// skull's axes about the head centre and a turn of the skull joint, by trimmed point-to-plane least squares
// on closest scan points with agreeing normals. Neck vertices follow by their skull weight. Changes the
// rest shape (head scale, skull joint centre), and the skull rotation of the pose.
Result<HeadFitResult> fitHead(const body::GenericBody& generic, const ScanIndex& scan,
                              const RefineOptions& options, avatar::FittedBody& fitted);

// What the hand length fit changed.
struct LengthFitResult {
  struct Part {
    std::string joint;           // the hand's root: l_wrist or r_wrist
    double scale = 1.0;          // total stretch along the part's axis (1 = unchanged)
    std::size_t scanPoints = 0;  // scan points of the part in the last round (too few: left alone)
    double avatarTipM = 0;       // last round: the skin's tip ahead of the root along the axis (m)
    double scanTipM = 0;         // last round: the scan's (m)
  };
  std::vector<Part> parts;
};
// Stretches (or shortens) each hand along its axis (wrist -> mean of its skin) so the skin's farthest
// point ahead of the wrist reaches as far as the scan's (the 99.5th percentile, along the scan hand's own
// axis, of the scan points whose closest skin is that hand); a stretch beyond 1 +- handLengthMaxChange
// (the fingers missing from the scan) leaves the hand alone. Two rounds. Changes the rest shape (skin
// ahead of the wrist by its weight on the hand, the hand's joint centres).
Result<LengthFitResult> fitHandLengths(const body::GenericBody& generic, const ScanIndex& scan,
                                       const RefineOptions& options, avatar::FittedBody& fitted);

// Rotates joint `joint` by the world rotation `delta` about its capture centre (children follow).
Status rotateJointWorld(avatar::FittedBody& fitted, int joint, const Eigen::Matrix3d& delta);

// What projection did (the last round's gate statistics and the final provenance counts).
struct ProjectionResult {
  std::size_t accepted = 0, refusedNoHit = 0, refusedNormal = 0, refusedConfidence = 0, refusedSegment = 0,
              refusedStep = 0, refusedFeature = 0;
  std::size_t scan = 0, photo = 0, blended = 0, feature = 0;  // final provenance counts
  int relanded = 0;  // vertices landed on the scan again after the folds were resolved
  int rounds = 0;
};
// Projects the capture skin onto the scan along vertex normals (both directions), smooths between
// rounds, diffuses displacement into refused vertices, resolves folds (untangling, then the photo shape as
// the last resort), lands the untangled skin on the scan again where that folds nothing, sets provenance
// and scanDistance, and stores the result as restPositions (exact inverse skinning).
// crownAnchor (empty, or the capture skin before alignment and posture): skull skin with no scan hit at
// all keeps that place (the photo clone's crown) instead of following the head's posture.
Result<ProjectionResult> projectToScan(const body::GenericBody& generic, const ScanIndex& scan,
                                       const RefineOptions& options, avatar::FittedBody& fitted,
                                       std::span<const Vec3> crownAnchor = {});

// Signed distance along each vertex normal of the capture skin to the scan (nearest hit both ways within
// maxDistance; NaN where none).
Result<std::vector<float>> scanDistances(const body::GenericBody& generic, const ScanIndex& scan,
                                         const avatar::FittedBody& fitted, double maxDistance);

}  // namespace station::refine
