// Posture correction: joint rotations of the spine and limbs fitted to the scan, skin following by LBS.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <string>

#include "fitting/hanim/hanim.h"
#include "fitting/refine/stages.h"

namespace station::refine {
namespace {

constexpr double kPi = 3.14159265358979323846;

// One corrected joint and the joints whose skin it is fitted with.
struct PostureJoint {
  const char* joint;
  std::vector<const char*> bodyOf;  // joints whose dominated vertices move rigidly with `joint`
};

const std::vector<PostureJoint>& postureJoints() {
  static const std::vector<PostureJoint> list = {
      {"vl5", {"vl5", "vl3", "vl1", "vt10", "vt6"}},
      {"l_shoulder", {"l_shoulder"}},
      {"r_shoulder", {"r_shoulder"}},
      {"l_elbow", {"l_elbow"}},
      {"r_elbow", {"r_elbow"}},
      {"l_hip", {"l_hip"}},
      {"r_hip", {"r_hip"}},
      {"l_knee", {"l_knee"}},
      {"r_knee", {"r_knee"}},
  };
  return list;
}

// Vertices whose summed weight on `joints` is at least minWeight, outside feature regions.
std::vector<std::uint32_t> dominated(const body::GenericBody& generic, const std::vector<int>& joints,
                                     float minWeight) {
  std::vector<std::uint32_t> out;
  for (std::size_t v = 0; v < generic.weights.size(); ++v) {
    if (body::isFeatureSuperior(generic.regions[v])) continue;
    float sum = 0;
    for (int k = 0; k < body::kMaxInfluences; ++k)
      if (std::find(joints.begin(), joints.end(), generic.weights[v].joints[k]) != joints.end())
        sum += generic.weights[v].weights[k];
    if (sum >= minWeight) out.push_back(static_cast<std::uint32_t>(v));
  }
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
                                     const RefineOptions& options, avatar::FittedBody& fitted) {
  PostureResult result;
  std::vector<std::vector<std::uint32_t>> sets;
  std::vector<int> jointIds;
  for (const PostureJoint& pj : postureJoints()) {
    std::vector<int> ids;
    for (const char* name : pj.bodyOf)
      ids.push_back(*hanim::jointIndex(name));
    sets.push_back(dominated(generic, ids, 0.7f));
    jointIds.push_back(*hanim::jointIndex(pj.joint));
    result.changes.push_back({pj.joint, 0.0, 0});
  }
  std::vector<Eigen::Quaterniond> start = fitted.pose.rotations;
  const double maxAngle = options.postureMaxAngleDeg * kPi / 180.0;
  for (int pass = 0; pass < options.postureIterations; ++pass) {
    for (std::size_t j = 0; j < jointIds.size(); ++j) {
      const std::vector<std::uint32_t>& set = sets[j];
      if (set.size() < 10) continue;
      STATION_ASSIGN_OR_RETURN(const Mesh skin, avatar::captureMesh(generic, fitted));
      STATION_ASSIGN_OR_RETURN(const std::vector<Vec3> centres, avatar::captureJointCentres(fitted));
      const Vec3 centre = centres[jointIds[j]];
      std::vector<Vec3f> points(set.size());
      for (std::size_t i = 0; i < set.size(); ++i)
        points[i] = skin.positions[set[i]].cast<float>();
      std::vector<ClosestPoint> closest(points.size());
      scan.caster.closestPoints(points, static_cast<float>(options.postureMaxDistance), closest);
      Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
      Vec3 b = Vec3::Zero();
      std::size_t used = 0;
      for (std::size_t i = 0; i < set.size(); ++i) {
        if (!closest[i].found()) continue;
        const Vec3f& nf = scan.triangleNormals[closest[i].triangle];
        if (nf.dot(skin.normals[set[i]]) < 0.5f) continue;
        const Vec3 n = nf.cast<double>();
        const Vec3 p = skin.positions[set[i]];
        const Vec3 row = (p - centre).cross(n);
        a += row * row.transpose();
        b += row * (closest[i].point.cast<double>() - p).dot(n);
        ++used;
      }
      result.changes[j].correspondences = used;
      if (used < 30) continue;
      // Damping keeps the poorly observed twist about the bone axis small.
      a += Eigen::Matrix3d::Identity() * (a.trace() * 0.02 + 1e-9);
      Vec3 w = a.ldlt().solve(b);
      if (!w.allFinite()) continue;
      const double angle = std::min(w.norm(), maxAngle);
      if (angle < 1e-6) continue;
      w = w.normalized() * angle;
      STATION_TRY(
          rotateJointWorld(fitted, jointIds[j], Eigen::AngleAxisd(angle, w.normalized()).toRotationMatrix()));
    }
    ++result.passes;
  }
  for (std::size_t j = 0; j < jointIds.size(); ++j) {
    const int id = jointIds[j];
    const double deg = start[id].angularDistance(fitted.pose.rotations[id]) * 180.0 / kPi;
    result.changes[j].angleDeg = deg;
    result.maxChangeDeg = std::max(result.maxChangeDeg, deg);
  }
  return result;
}

}  // namespace station::refine
