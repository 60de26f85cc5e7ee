// Posture correction: joint rotations of the spine and limbs fitted to the scan, skin following by LBS.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <functional>
#include <string>

#include "core/log.h"
#include "fitting/hanim/hanim.h"
#include "fitting/refine/stages.h"

namespace station::refine {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRadiusFactor = 2.5;    // radius of the next pass / 90th percentile distance of this one
constexpr double kMinRadius = 0.015;     // m
constexpr double kCoarseRadius = 0.04;   // m: above this radius large sets are sampled sparsely
constexpr double kNeckMaxStepDeg = 3.0;  // largest neck (vc4) correction per pass (degrees)
constexpr double kNeckUpperShare = 0.6;  // share of the neck's correction the upper neck (vc2) turns

// One corrected joint, the joints whose skin it is fitted with, and its level in the chain: joints of one
// level lie in disjoint subtrees, so one capture skin serves the whole level.
struct PostureJoint {
  std::string joint;
  std::vector<std::string> bodyOf;  // joints whose dominated vertices move rigidly with `joint`
  int level = 0;
  bool extremity = false;  // hand or foot: its (feature-superior) skin is fitted where the scan is reliable
  double maxStepDeg = 0;   // largest rotation per pass (degrees); 0 = options.postureMaxAngleDeg
  // The child joint that takes `childShare` of each correction (the rest turns `joint`): a bend spread over
  // two joints of a chain, as the neck's nod is over its vertebrae.
  std::string sharedWith{};
  double childShare = 0;
};

// Names of `joint` and every joint below it.
std::vector<std::string> subtree(const std::string& joint) {
  std::vector<std::string> out;
  const int root = *hanim::jointIndex(joint);
  for (int j = 0; j < hanim::kJointCount; ++j)
    if (hanim::isAncestorOrSelf(root, j)) out.emplace_back(hanim::joints()[j].name);
  return out;
}

const std::vector<PostureJoint>& postureJoints() {
  static const std::vector<PostureJoint> list = [] {
    std::vector<PostureJoint> l = {{"vl5", {"vl5", "vl3", "vl1", "vt10", "vt6"}, 0, false}};
    // Neck and head as one rigid part about the neck base: the trunk fit above swings the head by the
    // whole spine's lever and the stand-in's head sits off the scan's by centimetres (females) otherwise.
    // Few degrees per pass: the head's shape differs from the stand-in's too, a larger step chases it.
    // The scan's head leans 8-14 degrees further forward than the photo clone's on every body; turned at the
    // neck's base alone, the front of the neck base crowded and folded, and untangling those folds pulled
    // the upper chest 1-2 cm off the scan (female_heavy: neck p95 12.7 mm, bust girth short). The upper
    // neck (vc2) takes 60 % of the nod.
    l.push_back({"vc4", {"vc4", "vc2", "skullbase"}, 1, false, kNeckMaxStepDeg, "vc2", kNeckUpperShare});
    for (const std::string side : {"l_", "r_"}) {
      l.push_back({side + "shoulder", {side + "shoulder"}, 1, false});
      l.push_back({side + "hip", {side + "hip"}, 1, false});
      l.push_back({side + "elbow", {side + "elbow"}, 2, false});
      l.push_back({side + "knee", {side + "knee"}, 2, false});
      // Hands and feet as rigid wholes, then the toes (midtarsal: the toe block the scan shows ahead of
      // the foot), and each finger and the thumb phalanx by phalanx from its base: a relaxed hand curls
      // its fingers mostly in the two outer joints, which a finger fitted rigidly from its base misses
      // (its tip stayed 25-40 mm off the scan).
      l.push_back({side + "wrist", subtree(side + "wrist"), 3, true});
      l.push_back({side + "ankle", subtree(side + "ankle"), 3, true});
      l.push_back({side + "midtarsal", subtree(side + "midtarsal"), 4, true});
      for (const char* finger : {"thumb", "index", "middle", "ring", "pinky"})
        for (int phalanx = 1; phalanx <= 3; ++phalanx) {
          const std::string name = side + finger + std::to_string(phalanx);
          l.push_back({name, subtree(name), 3 + phalanx, true});
        }
    }
    std::stable_sort(l.begin(), l.end(),
                     [](const PostureJoint& a, const PostureJoint& b) { return a.level < b.level; });
    return l;
  }();
  return list;
}

// Vertices whose summed weight on `joints` is at least minWeight (outside feature regions unless
// `features`).
std::vector<std::uint32_t> dominated(const body::GenericBody& generic, const std::vector<int>& joints,
                                     float minWeight, bool features) {
  std::vector<std::uint8_t> flags(hanim::kJointCount, 0);
  for (int j : joints)
    flags[j] = 1;
  const std::vector<float> weight = weightOnJoints(generic, flags);
  std::vector<std::uint32_t> out;
  for (std::size_t v = 0; v < weight.size(); ++v)
    if ((features || !body::isFeatureSuperior(generic.regions[v])) && weight[v] >= minWeight)
      out.push_back(static_cast<std::uint32_t>(v));
  return out;
}

}  // namespace

Status rotateJointWorld(avatar::FittedBody& fitted, int joint, const Eigen::Matrix3d& delta) {
  if (joint < 0 || joint >= static_cast<int>(fitted.pose.rotations.size()))
    return Error(ErrorCode::kInvalidArgument, "refine: joint index " + std::to_string(joint) +
                                                  " is outside the pose; pass an LOA-2 joint index");
  STATION_ASSIGN_OR_RETURN(const std::vector<Eigen::Isometry3d> world, avatar::captureJointWorld(fitted));
  const int parent = hanim::joints()[joint].parent;
  if (parent < 0) {
    const Vec3 centre = world[joint].translation();
    moveFitted(fitted, delta, centre - delta * centre);
    return Status{};
  }
  const Eigen::Matrix3d rp = world[parent].linear();
  const Eigen::Quaterniond q(rp.transpose() * delta * rp);
  fitted.pose.rotations[joint] = (q * fitted.pose.rotations[joint]).normalized();
  return Status{};
}

Result<PostureResult> correctPosture(const body::GenericBody& generic, const ScanIndex& scan,
                                     const RefineOptions& options, avatar::FittedBody& fitted,
                                     const std::function<Status()>& afterChain) {
  PostureResult result;
  std::vector<std::vector<std::uint32_t>> sets;
  std::vector<int> jointIds;
  const std::vector<PostureJoint>& joints = postureJoints();
  const float extremityCos =
      static_cast<float>(std::cos(options.extremityPostureMaxNormalAngleDeg * kPi / 180.0));
  for (const PostureJoint& pj : joints) {
    std::vector<int> ids;
    for (const std::string& name : pj.bodyOf)
      ids.push_back(*hanim::jointIndex(name));
    sets.push_back(dominated(generic, ids, 0.7f, pj.extremity));
    jointIds.push_back(*hanim::jointIndex(pj.joint));
    result.changes.push_back({pj.joint, 0.0, 0});
  }
  // Search radius per joint: the full postureMaxDistance in the first pass, then kRadiusFactor times the
  // 90th percentile distance of that joint's last pass (pairs beyond it are far in the tail anyway).
  std::vector<double> radius(jointIds.size(), options.postureMaxDistance);
  std::vector<Eigen::Quaterniond> start = fitted.pose.rotations;
  const double maxAngle = options.postureMaxAngleDeg * kPi / 180.0;
  // The passes over the whole chain, then extremityPosturePasses over the hands and feet alone (a finger
  // reaches its curl a phalanx per pass, each step bounded).
  // The capture skin: positions and normals only (triangles set once; no UVs or groups copied per level).
  Mesh skin;
  skin.triangles = generic.skin.triangles;
  bool afterChainDone = false;
  for (int pass = 0; pass < options.postureIterations + options.extremityPosturePasses; ++pass) {
    const bool extremitiesOnly = pass >= options.postureIterations;
    if (pass == options.postureIterations && afterChain) {
      STATION_TRY(afterChain());
      afterChainDone = true;
    }
    std::vector<Vec3> centres;
    for (std::size_t j = 0; j < jointIds.size(); ++j) {
      if (extremitiesOnly && !joints[j].extremity) continue;
      if (j == 0 || joints[j].level != joints[j - 1].level || (extremitiesOnly && !joints[j - 1].extremity)) {
        STATION_ASSIGN_OR_RETURN(skin.positions, avatar::capturePositions(generic, fitted));
        skin.normals = computeVertexNormals(skin);
        STATION_ASSIGN_OR_RETURN(centres, avatar::captureJointCentres(fitted));
      }
      // With the wide first-pass radius (the costly queries) every other vertex of a large set does.
      std::vector<std::uint32_t> sparse;
      if (radius[j] > kCoarseRadius && sets[j].size() >= 200)
        for (std::size_t i = 0; i < sets[j].size(); i += 2)
          sparse.push_back(sets[j][i]);
      const std::vector<std::uint32_t>& set = sparse.empty() ? sets[j] : sparse;
      const bool extremity = joints[j].extremity;
      if (set.size() < 10) continue;
      const Vec3 centre = centres[jointIds[j]];
      std::vector<Vec3f> points(set.size());
      for (std::size_t i = 0; i < set.size(); ++i)
        points[i] = skin.positions[set[i]].cast<float>();
      std::vector<ClosestPoint> closest(points.size());
      scan.caster.closestPoints(points, static_cast<float>(radius[j]), closest);
      std::vector<float> found;
      for (const ClosestPoint& c : closest)
        if (c.found()) found.push_back(c.distance);
      if (found.size() >= 30) {
        const std::size_t k = found.size() * 9 / 10;
        std::nth_element(found.begin(), found.begin() + k, found.end());
        radius[j] = std::clamp(kRadiusFactor * found[k], kMinRadius, options.postureMaxDistance);
      }
      Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
      Vec3 b = Vec3::Zero();
      std::size_t used = 0, refusedNormal = 0, refusedConfidence = 0;
      for (std::size_t i = 0; i < set.size(); ++i) {
        if (!closest[i].found()) continue;
        const Vec3f& nf = scan.triangleNormals[closest[i].triangle];
        // Hands and feet: only where the scan is confident; their normal gate is wider than the limbs'
        // (a straight generic finger meets its curled scan at 30-60 degrees, a tighter gate left it
        // fewer pairs than it needs), the trunk and limbs keep 60 degrees.
        if (nf.dot(skin.normals[set[i]]) < (extremity ? extremityCos : 0.5f)) {
          ++refusedNormal;
          continue;
        }
        if (extremity && scan.confidenceAt(closest[i].triangle, closest[i].u, closest[i].v) <
                             static_cast<float>(options.minConfidence)) {
          ++refusedConfidence;
          continue;
        }
        const Vec3 n = nf.cast<double>();
        const Vec3 p = skin.positions[set[i]];
        const Vec3 row = (p - centre).cross(n);
        a += row * row.transpose();
        b += row * (closest[i].point.cast<double>() - p).dot(n);
        ++used;
      }
      result.changes[j].correspondences = used;
      logger("refine")->debug(
          "posture pass {} {}: {} vertices, {} found, {} refused (normal), {} (confidence), "
          "{} used, next radius {:.3f} m",
          pass, joints[j].joint, set.size(), found.size(), refusedNormal, refusedConfidence, used, radius[j]);
      if (used < (extremity ? 12u : 30u)) continue;
      // Damping keeps the poorly observed twist about the bone axis small.
      a += Eigen::Matrix3d::Identity() * (a.trace() * 0.02 + 1e-9);
      Vec3 w = a.ldlt().solve(b);
      if (!w.allFinite()) continue;
      const double stepLimit =
          joints[j].maxStepDeg > 0 ? std::min(maxAngle, joints[j].maxStepDeg * kPi / 180.0) : maxAngle;
      const double angle = std::min(w.norm(), stepLimit);
      if (angle < 1e-6) continue;
      const Vec3 axis = w.normalized();
      const double share = joints[j].sharedWith.empty() ? 0.0 : joints[j].childShare;
      STATION_TRY(rotateJointWorld(fitted, jointIds[j],
                                   Eigen::AngleAxisd((1 - share) * angle, axis).toRotationMatrix()));
      if (share > 0)
        STATION_TRY(rotateJointWorld(fitted, *hanim::jointIndex(joints[j].sharedWith),
                                     Eigen::AngleAxisd(share * angle, axis).toRotationMatrix()));
    }
    ++result.passes;
  }
  if (!afterChainDone && afterChain) STATION_TRY(afterChain());
  auto changeOf = [&](int id) {
    const double deg = start[id].angularDistance(fitted.pose.rotations[id]) * 180.0 / kPi;
    result.maxChangeDeg = std::max(result.maxChangeDeg, deg);
    return deg;
  };
  for (std::size_t j = 0; j < jointIds.size(); ++j)
    result.changes[j].angleDeg = changeOf(jointIds[j]);
  for (std::size_t j = 0; j < jointIds.size(); ++j)  // the joints that shared a correction, after the list
    if (!joints[j].sharedWith.empty())
      result.changes.push_back({joints[j].sharedWith, changeOf(*hanim::jointIndex(joints[j].sharedWith)),
                                result.changes[j].correspondences});
  return result;
}

}  // namespace station::refine
