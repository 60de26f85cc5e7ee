#pragma once
// A fitted avatar: the generic body's structure with one visitor's shape (default-pose positions and joint
// centres) and capture posture (a pose of the H-Anim skeleton). Photo-cloning produces one, refinement and
// post-processing improve it, exporters and the report read it. Posing is linear blend skinning with the
// generic weights, so "capture positions" and "rest positions" convert both ways exactly.

#include <cstdint>
#include <span>
#include <vector>

#include "core/mesh.h"
#include "core/result.h"
#include "fitting/animation/skeleton.h"
#include "fitting/animation/skinning.h"
#include "fitting/body/generic_body.h"

namespace station::avatar {

// Where a vertex's fitted position came from.
enum class Provenance : std::uint8_t {
  kGeneric = 0,  // untouched generic shape (scaled)
  kPhoto = 1,    // photo-cloned (silhouettes)
  kScan = 2,     // projected onto the range surface
  kBlended = 3,  // smoothly blended between scan and photo (near a refused hit)
  kFeature = 4,  // feature-superior region kept from the photos
};
// Short stable name ("generic", "photo", "scan", "blended", "feature"), for JSON.
const char* provenanceName(Provenance provenance);

// One visitor's body on the generic structure.
struct FittedBody {
  std::vector<Vec3> restPositions;     // skin in the H-Anim default pose (every joint identity), metres
  std::vector<Vec3> restJointCentres;  // 71 joint centres in the default pose, metres
  animation::Pose pose;                // capture posture: local rotations + root translation (world frame)
  std::vector<Provenance> provenance;  // per vertex
  std::vector<float> scanDistance;     // per vertex signed distance to the scan (m), NaN where none
};

// The generic body as a FittedBody: generic positions and centres, identity pose, provenance kGeneric.
FittedBody genericFitted(const body::GenericBody& body);

// The skin influences of the generic body in the animation module's form.
std::vector<animation::SkinInfluence> skinInfluences(const body::GenericBody& body);

// World transforms of every joint in the fitted body's capture pose (rest centres + pose).
Result<std::vector<Eigen::Isometry3d>> captureJointWorld(const FittedBody& fitted);
// Joint centres in the capture pose, world frame.
Result<std::vector<Vec3>> captureJointCentres(const FittedBody& fitted);
// Skin positions in the capture pose, world frame (LBS with the generic weights).
Result<std::vector<Vec3>> capturePositions(const body::GenericBody& body, const FittedBody& fitted);
// The capture-pose skin as a Mesh: generic triangles, normals, UVs, one group per segment.
Result<Mesh> captureMesh(const body::GenericBody& body, const FittedBody& fitted);

// Inverse skinning: the default-pose positions that the fitted body's rest joint centres and pose skin to
// `capture` (one per vertex, world frame). Exact for LBS (each vertex's blended matrix is inverted).
Result<std::vector<Vec3>> restFromCapture(const body::GenericBody& body, const FittedBody& fitted,
                                          std::span<const Vec3> capture);

// Checks sizes agree with the structure (positions, centres, pose, provenance, distances) and values are
// finite; the error names the first bad field.
Status checkFitted(const body::GenericBody& body, const FittedBody& fitted);

}  // namespace station::avatar
