#pragma once
// Skinning: linear blend (LBS) and dual-quaternion (DQS) deformation of a skin bound in the default pose,
// positions and normals, parallel over vertices. Works on plain arrays (any skin, any skeleton).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "core/result.h"

namespace station::animation {

// Up to four joint influences of one vertex. Unused slots have weight 0 (their joint index is ignored).
struct SkinInfluence {
  std::array<std::uint16_t, 4> joints{0, 0, 0, 0};  // joint indices into the skeleton
  std::array<float, 4> weights{0, 0, 0, 0};         // >= 0; normalised to sum 1 when skinning
};

// Which blending to use.
enum class SkinningMethod {
  kLinear,          // linear blend skinning: blend the joint matrices (fast; thins at sharp bends)
  kDualQuaternion,  // dual-quaternion skinning: blend rigid motions (keeps volume at twists)
};

// The skin in the default pose and how it is bound to the skeleton.
struct SkinBinding {
  std::span<const Eigen::Vector3d> restPositions;     // default-pose vertex positions, metres
  std::span<const Eigen::Vector3f> restNormals;       // default-pose unit normals (empty: no normals out)
  std::span<const SkinInfluence> influences;          // one per vertex
  std::span<const Eigen::Vector3d> jointRestCentres;  // default-pose joint centres, metres, one per joint
};

// Deformed skin: positions and (when the binding has normals) unit normals.
struct SkinnedVertices {
  std::vector<Eigen::Vector3d> positions;  // metres
  std::vector<Eigen::Vector3f> normals;    // unit length; empty when the binding has none
};

// The per-joint skinning transforms: jointWorld[j] * Translation(-jointRestCentres[j]) (default-pose body
// coordinates to posed world coordinates; identity for every joint in the default pose).
std::vector<Eigen::Isometry3d> skinningTransforms(std::span<const Eigen::Isometry3d> jointWorld,
                                                  std::span<const Eigen::Vector3d> jointRestCentres);

// Linear blend skinning for joint world transforms from evaluatePose. `out` is resized and reused across
// calls. Errors: sizes disagree, a joint index out of range, a vertex with no positive weight (names the
// vertex).
Status skinLbs(const SkinBinding& binding, std::span<const Eigen::Isometry3d> jointWorld,
               SkinnedVertices& out);
// Dual-quaternion skinning; same contract as skinLbs.
Status skinDqs(const SkinBinding& binding, std::span<const Eigen::Isometry3d> jointWorld,
               SkinnedVertices& out);
// skinLbs or skinDqs by method.
Status skin(const SkinBinding& binding, std::span<const Eigen::Isometry3d> jointWorld, SkinningMethod method,
            SkinnedVertices& out);

}  // namespace station::animation
