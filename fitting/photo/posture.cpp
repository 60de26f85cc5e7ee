// Posture estimation by matching detector outputs on the photo and on the posed generic body.
#include "fitting/photo/posture.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "fitting/avatar/avatar.h"
#include "fitting/photo/shape_fit.h"

namespace station::photo {
namespace {

// Each feature's mean position over the phases that found it, in the order first found.
std::vector<PlaneFeature> meanFeatures(const std::vector<std::vector<PlaneFeature>>& phases) {
  std::vector<PlaneFeature> out;
  std::vector<int> count;
  for (const std::vector<PlaneFeature>& features : phases) {
    for (const PlaneFeature& f : features) {
      std::size_t i = 0;
      while (i < out.size() && out[i].name != f.name)
        ++i;
      if (i == out.size()) {
        out.push_back({f.name, Eigen::Vector2d::Zero(), 0.0});
        count.push_back(0);
      }
      out[i].hy += f.hy;
      out[i].confidence += f.confidence;
      ++count[i];
    }
  }
  for (std::size_t i = 0; i < out.size(); ++i) {
    out[i].hy /= count[i];
    out[i].confidence /= count[i];
  }
  return out;
}

// The generic body's skin posed with `posture` (positions and triangles only: what the rasters need).
Result<Mesh> posedGeneric(const body::GenericBody& generic, const Posture& posture) {
  avatar::FittedBody posed = avatar::genericFitted(generic);
  posed.pose = poseFromPosture(posture);
  Mesh mesh;
  STATION_ASSIGN_OR_RETURN(mesh.positions, avatar::capturePositions(generic, posed));
  mesh.triangles = generic.skin.triangles;
  return mesh;
}

// Features of the generic body posed with `posture`, in the front and side views: the mean over `phases`
// rasters of the posed mesh, their grids moved by sub-cell offsets (viewPlanesOfMesh). One raster's features
// move by whole cells (extreme cells, single rows), so an estimate corrected from them is a staircase of its
// inputs and the iteration stops anywhere within a cell's worth of angle; their mean follows the mesh by
// fractions of a cell.
Status detectPosed(const body::GenericBody& generic, const Posture& posture, const CameraModel& frontCam,
                   const CameraModel& sideCam, double step, int phases, std::vector<PlaneFeature>& front,
                   std::vector<PlaneFeature>& side) {
  STATION_ASSIGN_OR_RETURN(const Mesh mesh, posedGeneric(generic, posture));
  const std::vector<PlaneMask> frontPlanes = viewPlanesOfMesh(mesh, frontCam, false, step, phases);
  const std::vector<PlaneMask> sidePlanes = viewPlanesOfMesh(mesh, sideCam, true, step, phases);
  std::vector<std::vector<PlaneFeature>> fronts(phases), sides(phases);
  for (int i = 0; i < phases; ++i) {
    fronts[i] = detectFrontFeatures(frontPlanes[i]);
    sides[i] = detectSideFeatures(sidePlanes[i], fronts[i]);
  }
  front = meanFeatures(fronts);
  side = meanFeatures(sides);
  return ok();
}

// Mean z of the back and buttock extremes of side features (the rough fit's depth reference); NaN if absent.
double depthReference(const std::vector<PlaneFeature>& side) {
  const PlaneFeature* back = findFeature(side, "back");
  const PlaneFeature* buttock = findFeature(side, "buttock");
  return back && buttock ? 0.5 * (back->hy.x() + buttock->hy.x()) : std::nan("");
}

// The mean of postures, angle by angle.
Posture meanPosture(const std::vector<Posture>& postures) {
  Posture m;
  double* out[] = {&m.lShoulderAbductionDeg, &m.rShoulderAbductionDeg, &m.lElbowFlexionDeg,
                   &m.rElbowFlexionDeg,      &m.lHipAbductionDeg,      &m.rHipAbductionDeg,
                   &m.lElbowOutwardDeg,      &m.rElbowOutwardDeg,      &m.lShoulderFlexionDeg,
                   &m.rShoulderFlexionDeg};
  for (double* v : out)
    *v = 0;
  for (const Posture& p : postures) {
    const double in[] = {p.lShoulderAbductionDeg, p.rShoulderAbductionDeg, p.lElbowFlexionDeg,
                         p.rElbowFlexionDeg,      p.lHipAbductionDeg,      p.rHipAbductionDeg,
                         p.lElbowOutwardDeg,      p.rElbowOutwardDeg,      p.lShoulderFlexionDeg,
                         p.rShoulderFlexionDeg};
    for (std::size_t i = 0; i < std::size(in); ++i)
      *out[i] += in[i] / static_cast<double>(postures.size());
  }
  return m;
}

}  // namespace

double armScale(const std::vector<PlaneFeature>& photoFront, const std::vector<PlaneFeature>& genericFront) {
  double sum = 0;
  int n = 0;
  for (auto [a, w] : {std::pair<const char*, const char*>{"l_acromion", "l_wrist_centroid"},
                      {"r_acromion", "r_wrist_centroid"}}) {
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
  // Two stages. Coarse: one raster per view (cheap), until no angle moves by more than kCoarseDeg or after
  // kCoarse detections; it lands anywhere within a cell's worth of angle. Fine: kFine detections on kPhases
  // sub-cell phases, each followed by a correction; each correction shrinks the coarse stage's error to its
  // contraction (~0.2), but the features still jitter by ~1 mm (a quarter cell), ~0.3 degrees of elbow, so
  // the mean of the fine corrections' estimates is returned.
  constexpr int kCoarse = 6, kFine = 3, kPhases = 4;
  constexpr double kCoarseDeg = 0.5;
  // The elbow's correction: the reach residual (photo - posed generic, in forearm lengths) over the slope of
  // the reach in sin(flexion). The forearm alone gives slope 1, but bending the elbow also shortens the arm
  // in the front view, which raises the rough fit's arm scale and so the reach (slope 2.2-2.7 measured on
  // male_heavy_short): slope 1 overshot, the estimate oscillated by +-5 degrees and stopped wherever the
  // sixth detection left it. Iteration 0 (the rest pose, arms down) keeps slope 1 as its starting guess.
  constexpr double kReachSlope = 2.0;
  int fine = 0;
  std::vector<Posture> polished;
  for (;; ++iteration) {
    STATION_TRY(detectPosed(generic, q, frontCam, sideCam, step, fine > 0 ? kPhases : 1, out.genericFront,
                            out.genericSide));
    Posture next = q;
    const LimbAngles g = limbAngles(out.genericFront);
    const PlaneFeature* handG = findFeature(out.genericSide, "hand_front");
    // The hands' forward reach is measured from the depth reference the rough fit places the body by (the
    // mean of the back and buttock extremes), so the fitted hands land where the photo's are even when the
    // body stands farther forward or backward than the generic one.
    const double refG = depthReference(out.genericSide);
    if (handP && handG && std::isfinite(refP) && std::isfinite(refG)) {
      const double sinFlex = std::sin(q.lElbowFlexionDeg * M_PI / 180.0);
      // The generic body is posed unscaled, the rough fit then scales its arms about the shoulders by the
      // front view's shoulder-to-wrist ratio (and keeps the shoulders' depth from the reference): the reach
      // compared is the one the fitted arm will have, else a long-armed visitor's reach read as more flexion.
      const double shoulderZ = J[25].z();
      const double sArm = armScale(pF, out.genericFront);
      const double reachP = handP->hy.x() - refP;
      // Plus one cell: the posed body used to be filled by OpenCV (every cell its outline touches, half a
      // cell too wide on every side: the hands half a cell farther forward, the back half a cell farther
      // back), and the reach comparison kept that offset; without it the elbows bend ~1 degree more
      // (side IoU -0.004, surface mean +0.3 mm on the photo bench).
      const double reachG = (shoulderZ - refG) + sArm * (handG->hy.x() - shoulderZ) + step;
      const double residual = (reachP - reachG) / forearm;
      const double s = std::clamp(sinFlex + residual / (iteration == 0 ? 1.0 : kReachSlope), 0.0, 0.98);
      next.lElbowFlexionDeg = next.rElbowFlexionDeg = std::asin(s) * 180.0 / M_PI;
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
    bend(next.lElbowOutwardDeg, !axisL && photo.lBendValid, photo.lBend, g.lBendValid, g.lBend);
    bend(next.rElbowOutwardDeg, !axisR && photo.rBendValid, photo.rBend, g.rBendValid, g.rBend);
    correct(next.lShoulderAbductionDeg, std::isfinite(armL(photo)), armL(photo), std::isfinite(armL(g)),
            armL(g));
    correct(next.rShoulderAbductionDeg, std::isfinite(armR(photo)), armR(photo), std::isfinite(armR(g)),
            armR(g));
    correct(next.lHipAbductionDeg, photo.lLegValid, photo.lLeg, g.lLegValid, g.lLeg);
    correct(next.rHipAbductionDeg, photo.rLegValid, photo.rLeg, g.rLegValid, g.rLeg);
    const double moved = std::max({std::abs(next.lElbowFlexionDeg - q.lElbowFlexionDeg),
                                   std::abs(next.lElbowOutwardDeg - q.lElbowOutwardDeg),
                                   std::abs(next.rElbowOutwardDeg - q.rElbowOutwardDeg),
                                   std::abs(next.lShoulderAbductionDeg - q.lShoulderAbductionDeg),
                                   std::abs(next.rShoulderAbductionDeg - q.rShoulderAbductionDeg),
                                   std::abs(next.lHipAbductionDeg - q.lHipAbductionDeg),
                                   std::abs(next.rHipAbductionDeg - q.rHipAbductionDeg)});
    q = next;
    if (fine > 0) polished.push_back(q);
    if (fine == kFine) {
      q = meanPosture(polished);
      break;
    }
    if (fine > 0 || (iteration > 0 && moved < kCoarseDeg) || iteration + 1 >= kCoarse) ++fine;
  }
  // The features returned (the rough fit's references) are one raster's, filled as before (OpenCV: every cell
  // the outline touches): the rough fit's scales were tuned to that fill, and the phases' (cell centres)
  // made the photo-only chain's neck girth 13-21 mm too large on four of six bodies.
  {
    STATION_ASSIGN_OR_RETURN(const Mesh mesh, posedGeneric(generic, q));
    out.genericFront = detectFrontFeatures(viewPlaneOfMesh(mesh, frontCam, false, step));
    out.genericSide = detectSideFeatures(viewPlaneOfMesh(mesh, sideCam, true, step), out.genericFront);
  }
  return out;
}

}  // namespace station::photo
