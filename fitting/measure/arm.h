#pragma once
// Arm landmarks found on the surface (internal to fitting/measure): the arm length and the upper-arm girth
// are taken between these, so the measurements are the skin's and not the convention of whichever skeleton
// placed the joints (ours sits 13-26 mm lateral of MakeHuman's shoulder and 20 mm in front of its elbow).

#include "core/mesh.h"
#include "core/result.h"

namespace station::measure::detail {

// One arm's landmarks, world frame, metres.
struct ArmLandmarks {
  Vec3 shoulder = Vec3::Zero();    // shoulder point: the top of the shoulder straight above the armpit
  Vec3 elbow = Vec3::Zero();       // where the upper arm's and the forearm's axes come closest
  Vec3 wrist = Vec3::Zero();       // on the forearm's axis, at its narrowest section before the hand
  Vec3 upperAxis = Vec3::UnitY();  // unit, along the upper arm from the shoulder towards the elbow
};

// A limb's axis: the line through the area centroids of its cross-sections.
struct Axis {
  Vec3 point = Vec3::Zero();       // a point on the axis (the centroids' mean)
  Vec3 direction = Vec3::UnitY();  // unit, from `from` towards `to`
};

// The axis of the limb between two joint centres: sections perpendicular to the limb at fractions s0..s1
// of the way from `from` to `to`, their centroids fitted by a line, then the sections cut again
// perpendicular to that line and fitted again (the joints only aim the first cut). Errors: fewer than three
// sections found a piece around the limb.
Result<Axis> limbAxis(const Mesh& mesh, const Vec3& from, const Vec3& to, double s0, double s1,
                      const char* what);

// The landmarks of one arm from the surface; the joint centres only aim the search (which sections to cut,
// where to look for the wrist); `lateral` is +1 when the arm's outside is +x (the left arm), -1 when it is
// -x. `side` names the arm in errors ("left", "right").
Result<ArmLandmarks> armLandmarks(const Mesh& mesh, const Vec3& shoulder, const Vec3& elbow,
                                  const Vec3& wrist, double lateral, const char* side);

}  // namespace station::measure::detail
