#pragma once
// Retargeting a BVH clip to the H-Anim joints: joint-name maps chosen by the file's names, axis and unit
// detection, rest-pose alignment (BVH T-pose versus H-Anim arms down), root motion scaled by leg length,
// and resampling to a chosen frame rate.

#include <Eigen/Core>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/result.h"
#include "fitting/animation/bvh.h"
#include "fitting/animation/motion.h"
#include "fitting/animation/skeleton.h"

namespace station::animation {

// One naming convention: which BVH joint drives which H-Anim joint.
struct NameMap {
  std::string name;         // e.g. "cmu-motionbuilder"
  std::string description;  // one line for reports
  std::vector<std::pair<std::string, std::string>>
      joints;                              // BVH name -> H-Anim 1.1 name ("" = known, not mapped)
  std::vector<std::string> knownPrefixes;  // BVH names starting with one of these are known and not mapped
};

// The built-in maps: CMU MotionBuilder-style (Hips/LeftUpLeg), generic MotionBuilder/Mixamo-style
// (Spine2, LeftHandIndex1), Daz/Poser-style (hip/lThigh/rShldr), the MakeHuman default rig
// (upperleg01.L) and the older MakeHuman game rig (UpLeg_L).
std::span<const NameMap> builtinNameMaps();

// How a BVH joint name is looked up in a map: exact, then ignoring case and any "namespace:" prefix.
// Returns the H-Anim name ("" for known-but-unmapped) or nullopt when the map does not know the name.
std::optional<std::string> lookupJoint(const NameMap& map, std::string_view bvhName);

// Options of retargetBvh.
struct RetargetOptions {
  std::string mapName;        // force a built-in map by name; empty = choose by the file's joint names
  double fps = 0;             // output frames per second (0 = keep the file's rate), (0, 1000]
  bool alignRestPose = true;  // compensate the BVH rest pose against the H-Anim default pose
  // Joints below the wrists keep the target's own hand shape: they take their wrist's rest alignment, so
  // the file's finger rotations act as changes from the file's rest hand. Off: each finger is also turned to
  // the file's rest finger direction (the CMU Daz files, whose fingers never move, would then hold our thumb
  // 86 degrees off its rest all clip long).
  bool keepTargetHandShape = true;
  // Likewise the trunk, neck and head (the joints without an l_/r_ side): both rest spines stand upright, and
  // turning each of ours to the file's bone directions would straighten our curved spine (the CMU Daz
  // files would hold vt6 40 degrees back and fold the skin below the neck all clip long).
  bool keepTargetSpineShape = true;
  // Share of each wrist's twist about the forearm axis moved to its elbow, in [0, 1]. Files put the forearm's
  // pronation on the hand joint (the CMU salsa turns the wrist 108 degrees about it), which collapses the
  // wrist under linear blend skinning; moved, the forearm skin twists with it and the hand turns exactly as
  // before (the forearm twist bones of game rigs do this; H-Anim LOA 2 has none).
  double wristTwistToElbow = 0.5;
  // Share of each shoulder's twist about the upper arm moved to its elbow, in [0, 1]: the upper arm's skin
  // twists less (the upper-arm twist bones of game rigs), the forearm and hand turn exactly as before.
  double shoulderTwistToElbow = 0.5;
  // Share of the head's turn about the vertical moved from skullbase down to vc2, in [0, 1]. The skull base
  // (atlanto-occipital) mostly nods; the atlanto-axial joint below does most of the turning. The nape then
  // twists over two joints instead of folding at one; the head turns exactly as before.
  double headTwistToNeck = 0.75;
  bool recentre = true;             // horizontal root motion starts at the target's default position
  bool snapAxes = true;             // round the detected up/left axes to the nearest file axis
  std::size_t minMappedJoints = 8;  // fewer mapped joints than this is an error (wrong map or not a body)
};

// What retargeting found and did.
struct RetargetReport {
  std::string mapName;                     // the map used
  std::vector<std::string> mappedJoints;   // "bvhName -> hanimName", in BVH order
  std::vector<std::string> unknownJoints;  // BVH joints the map does not know (each listed once, ignored)
  std::vector<std::string> undrivenLoa1;   // H-Anim LOA-1 joints no BVH joint drives (stay identity)
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();  // file frame -> H-Anim frame (rows: left, up, forward)
  double bvhLegLength = 0;  // hip-knee-ankle length in the BVH rest pose, file units
  double bvhHipHeight = 0;  // standing hip height of the BVH skeleton (leg length + ankle height), file units
  double targetHipHeight = 0;  // hip height of the target in its default pose, metres
  double rootScale = 0;        // metres per file unit applied to root motion (hip height ratio)
  double floorHeight = 0;      // lowest point of the clip along the file's up axis, file units
};

// A retargeted clip and its report.
struct RetargetResult {
  Motion motion;          // on the target skeleton's joints (names and order of `target`)
  RetargetReport report;  // what was matched and detected
};

// Retargets a parsed BVH onto `target` (default: the H-Anim LOA-2 skeleton). Unknown joints are logged once
// (module "animation") and ignored. Errors: no map fits, a forced map does not exist, the legs or the up axis
// cannot be found, a bad fps.
Result<RetargetResult> retargetBvh(const Bvh& bvh, const RetargetOptions& options = {},
                                   const Skeleton& target = hanimSkeleton());

// The map that fits a joint-name list best (most mapped names), with its count of mapped names.
std::pair<const NameMap*, std::size_t> chooseNameMap(std::span<const std::string> bvhNames);

}  // namespace station::animation
