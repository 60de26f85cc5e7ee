// Posture estimation by matching detector outputs on the photo and on the posed generic body.
#include "fitting/photo/posture.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "fitting/avatar/avatar.h"
#include "fitting/photo/shape_fit.h"

namespace station::photo {
namespace {

// Features of the generic body posed with `posture`, in the front and side views.
Status detectPosed(const body::GenericBody& generic, const Posture& posture, const CameraModel& frontCam,
                   const CameraModel& sideCam, double step, std::vector<PlaneFeature>& front,
                   std::vector<PlaneFeature>& side) {
  avatar::FittedBody posed = avatar::genericFitted(generic);
  posed.pose = poseFromPosture(posture);
  Mesh mesh;
  STATION_ASSIGN_OR_RETURN(mesh.positions, avatar::capturePositions(generic, posed));
  mesh.triangles = generic.skin.triangles;
  front = detectFrontFeatures(viewPlaneOfMesh(mesh, frontCam, false, step));
  side = detectSideFeatures(viewPlaneOfMesh(mesh, sideCam, true, step), front);
  return ok();
}

// Mean z of the back and buttock extremes of side features (the rough fit's depth reference); NaN if absent.
double depthReference(const std::vector<PlaneFeature>& side) {
  const PlaneFeature* back = findFeature(side, "back");
  const PlaneFeature* buttock = findFeature(side, "buttock");
  return back && buttock ? 0.5 * (back->hy.x() + buttock->hy.x()) : std::nan("");
}

}  // namespace

double armScale(const std::vector<PlaneFeature>& photoFront, const std::vector<PlaneFeature>& genericFront) {
  double sum = 0;
  int n = 0;
  for (auto [a, w] :
       {std::pair<const char*, const char*>{"l_acromion", "l_wrist"}, {"r_acromion", "r_wrist"}}) {
    const PlaneFeature *pa = findFeature(photoFront, a), *pw = findFeature(photoFront, w);
    const PlaneFeature *ga = findFeature(genericFront, a), *gw = findFeature(genericFront, w);
    if (!pa || !pw || !ga || !gw) continue;
    const double g = (ga->hy - gw->hy).norm();
    if (g < 1e-3) continue;
    sum += std::clamp((pa->hy - pw->hy).norm() / g, 0.75, 1.35);
    ++n;
  }
  return n ? sum / n : 1.0;
}

Result<PostureEstimate> estimatePosture(const body::GenericBody& generic, const CameraModel& frontCam,
                                        const CameraModel& sideCam, const std::vector<PlaneFeature>& pF,
                                        const std::vector<PlaneFeature>& pS, double step) {
  PostureEstimate out;
  Posture& q = out.posture;
  const LimbAngles photo = limbAngles(pF);
  const std::vector<Vec3>& J = generic.jointCentres;
  const double forearm = (J[26] - J[37]).norm();
  // The upper arm hangs in the front plane through the shoulder: the generic rest pose's upper arm leans
  // back (the elbow behind the shoulder), and nothing in the photos shows the upper arm's depth (in the side
  // views it lies over the torso), while the visitor holds the arms out to the sides as the booth asks. The
  // swing that brings it there: the rest upper arm's angle from straight down in the side plane.
  for (int s = 0; s < 2; ++s) {
    const Vec3 upper = J[s == 0 ? 26 : 50] - J[s == 0 ? 25 : 49];
    const double swing = std::atan2(upper.z(), -upper.y()) * 180.0 / M_PI;  // + = elbow in front
    (s == 0 ? q.lShoulderFlexionDeg : q.rShoulderFlexionDeg) = -swing;
  }
  const PlaneFeature* handP = findFeature(pS, "hand_front");
  const double refP = depthReference(pS);
  // Iteration 0 measures the generic body in its rest pose: the first estimate is the photo's angles minus
  // the rest pose's as the same detector sees them (not the joint lines, which the detector does not see).
  // Every later iteration poses the generic body with the estimate and corrects it from the difference.
  // Arm angle measure, per side, chosen once on the photo: the centreline of an arm that stands apart from
  // the torso (accurate when raised), else the outer edge of the upper arm (also when the arm touches the
  // torso or hangs close to it; its band is less reliable on raised arms).
  const bool axisL =
      std::isfinite(photo.lArmAxis) && photo.lArmAxis > 35.0 && std::abs(photo.lArmAxis - photo.lArm) < 8.0;
  const bool axisR =
      std::isfinite(photo.rArmAxis) && photo.rArmAxis > 35.0 && std::abs(photo.rArmAxis - photo.rArm) < 8.0;
  // The rest pose's arms hang close to the torso: iteration 0 always compares outer edges.
  int iteration = 0;
  auto armL = [&](const LimbAngles& a) { return axisL && iteration > 0 ? a.lArmAxis : a.lArm; };
  auto armR = [&](const LimbAngles& a) { return axisR && iteration > 0 ? a.rArmAxis : a.rArm; };
  constexpr int kIterations = 6;
  for (; iteration < kIterations; ++iteration) {
    STATION_TRY(detectPosed(generic, q, frontCam, sideCam, step, out.genericFront, out.genericSide));
    if (iteration == kIterations - 1) break;
    const LimbAngles g = limbAngles(out.genericFront);
    const PlaneFeature* handG = findFeature(out.genericSide, "hand_front");
    // The hands' forward reach is measured from the depth reference the rough fit places the body by (the
    // mean of the back and buttock extremes), so the fitted hands land where the photo's are even when the
    // body stands farther forward or backward than the generic one.
    const double refG = depthReference(out.genericSide);
    if (handP && handG && std::isfinite(refP) && std::isfinite(refG)) {
      const double flex = q.lElbowFlexionDeg * M_PI / 180.0;
      // The generic body is posed unscaled, the rough fit then scales its arms about the shoulders by the
      // front view's shoulder-to-wrist ratio (and keeps the shoulders' depth from the reference): the reach
      // compared is the one the fitted arm will have, else a long-armed visitor's reach read as more flexion.
      const double shoulderZ = J[25].z();
      const double sArm = armScale(pF, out.genericFront);
      const double reachP = handP->hy.x() - refP;
      const double reachG = (shoulderZ - refG) + sArm * (handG->hy.x() - shoulderZ);
      const double s = std::clamp(std::sin(flex) + (reachP - reachG) / forearm, 0.0, 0.98);
      q.lElbowFlexionDeg = q.rElbowFlexionDeg = std::asin(s) * 180.0 / M_PI;
    }
    // Damped and bounded: a detection that jumps between iterations must not run the pose away. A limb
    // the detector does not find on the posed body (an arm against the torso) keeps its estimate.
    const double gain = iteration == 0 ? 1.0 : 0.8;
    auto correct = [gain](double& v, bool ok1, double p, bool ok2, double gv) {
      if (ok1 && ok2) v = std::clamp(v + std::clamp(gain * (p - gv), -40.0, 40.0), -45.0, 120.0);
    };
    // The forearm's turn in the front plane at the elbow (a carrying angle), relative to the upper arm.
    auto bend = [gain](double& v, bool ok1, double p, bool ok2, double gv) {
      if (ok1 && ok2) v = std::clamp(v + std::clamp(gain * (p - gv), -10.0, 10.0), -20.0, 20.0);
    };
    // Only on arms measured by their edges: the centreline of a raised arm runs through the forearm too,
    // so a bend would feed back into its angle.
    bend(q.lElbowOutwardDeg, !axisL && photo.lBendValid, photo.lBend, g.lBendValid, g.lBend);
    bend(q.rElbowOutwardDeg, !axisR && photo.rBendValid, photo.rBend, g.rBendValid, g.rBend);
    correct(q.lShoulderAbductionDeg, std::isfinite(armL(photo)), armL(photo), std::isfinite(armL(g)),
            armL(g));
    correct(q.rShoulderAbductionDeg, std::isfinite(armR(photo)), armR(photo), std::isfinite(armR(g)),
            armR(g));
    correct(q.lHipAbductionDeg, photo.lLegValid, photo.lLeg, g.lLegValid, g.lLeg);
    correct(q.rHipAbductionDeg, photo.rLegValid, photo.rLeg, g.rLegValid, g.rLeg);
  }
  return out;
}

}  // namespace station::photo
