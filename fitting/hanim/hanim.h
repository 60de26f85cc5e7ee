#pragma once
// H-Anim tables as code: the 71 LOA-2 joints (fixed order = the joint order of every export), their
// segments, and the sites (feature points), with H-Anim 1.1 names, HAnim 2.0 aliases and default
// positions in the humanoid frame (metres, +Y up, faces +Z, left is +X). Source:
// /work/shared/reference/hanim-facts.md §2 (joints) and §3 (sites).

#include <Eigen/Core>

#include <optional>
#include <span>
#include <string_view>
#include <vector>

namespace station::hanim {

// Number of joints (and segments) at LOA 2, the skeleton every generic body and export uses.
inline constexpr int kJointCount = 71;
// Number of joints at LOA 1.
inline constexpr int kLoa1JointCount = 18;
// Level of articulation of the station's skeleton.
inline constexpr int kSkeletonLoa = 2;

// Which side of the body a joint or site is on (the visitor's left is +X).
enum class Side : unsigned char { kCentre, kLeft, kRight };

// Where a default position comes from.
enum class PositionSource : unsigned char {
  kTable,      // the reference table value, used as is (left side; centre with x set to 0)
  kMirrored,   // right side: the left-side value with x negated (the spec's right side is not symmetric)
  kEstimated,  // no table value exists (HAnim 2.0-only feature point): our anatomical estimate
};

// One LOA-2 joint and the segment attached to it.
struct JointDef {
  std::string_view name;          // H-Anim 1.1 joint name, e.g. "l_wrist"
  std::string_view alias;         // HAnim 2.0 joint name, e.g. "l_radiocarpal" (may equal name)
  int parent = -1;                // parent joint index at LOA 2 (effective parent), -1 for HumanoidRoot
  int loa = 0;                    // lowest level of articulation containing the joint, 0..2
  std::string_view segment;       // H-Anim 1.1 name of the segment attached to the joint, e.g. "l_hand"
  std::string_view segmentAlias;  // HAnim 2.0 segment name, e.g. "l_carpal"
  Side side = Side::kCentre;      // side of the body
  int mirror = -1;                // index of the same joint on the other side (itself for centre joints)
  Eigen::Vector3d tableCentre;    // centre exactly as in the reference table (m, humanoid frame)
  Eigen::Vector3d centre;         // symmetric default centre used by the generic body (m)
  PositionSource source = PositionSource::kTable;  // how `centre` was obtained from the table
};

// One site (H-Anim feature point / anthropometric landmark).
struct SiteDef {
  std::string_view name;          // H-Anim 1.1 / 200x template site name, e.g. "l_acromion"
  std::string_view alias;         // HAnim 2.0 feature-point name, empty when the 2.0 list has none
  std::string_view segment;       // segment that holds the site in the LOA-3 template, e.g. "l_clavicle"
  int joint = -1;                 // LOA-2 joint whose segment holds the site (LOA-3 segments fold upward)
  Side side = Side::kCentre;      // side of the body
  int mirror = -1;                // index of the same site on the other side (itself for centre sites)
  Eigen::Vector3d tablePosition;  // position exactly as in the reference table (m); estimate if none
  Eigen::Vector3d position;       // symmetric default position used by the generic body (m)
  PositionSource source = PositionSource::kTable;  // how `position` was obtained
};

// The 71 LOA-2 joints in the fixed export order (root first; parents always precede children).
std::span<const JointDef> joints();
// The sites in a fixed order.
std::span<const SiteDef> sites();

// Joint index from an H-Anim 1.1 name or a HAnim 2.0 alias; nullopt when unknown.
std::optional<int> jointIndex(std::string_view name);
// Joint index whose segment has this 1.1 or 2.0 name (segment index == joint index); nullopt when unknown.
std::optional<int> segmentIndex(std::string_view name);
// Site index from its 1.1/template name or its 2.0 alias; nullopt when unknown.
std::optional<int> siteIndex(std::string_view name);

// The nearest ancestor of `joint` present at `loa` (0..2); -1 for the root or when none.
int parentAtLoa(int joint, int loa);
// Indices of the joints present at `loa` (0..2), in the fixed order.
std::vector<int> jointsAtLoa(int loa);
// Direct children of `joint` at LOA 2, in the fixed order.
std::vector<int> children(int joint);
// True when `ancestor` is `joint` or lies on the path from `joint` to the root.
bool isAncestorOrSelf(int ancestor, int joint);

}  // namespace station::hanim
