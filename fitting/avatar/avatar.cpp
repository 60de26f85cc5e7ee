#include "fitting/avatar/avatar.h"

#include <cmath>
#include <limits>
#include <string>

#include "core/parallel.h"
#include "fitting/hanim/hanim.h"

namespace station::avatar {

const char* provenanceName(Provenance provenance) {
  switch (provenance) {
    case Provenance::kGeneric:
      return "generic";
    case Provenance::kPhoto:
      return "photo";
    case Provenance::kScan:
      return "scan";
    case Provenance::kBlended:
      return "blended";
    case Provenance::kFeature:
      return "feature";
  }
  return "unknown";
}

FittedBody genericFitted(const body::GenericBody& body) {
  FittedBody fitted;
  fitted.restPositions = body.skin.positions;
  fitted.restJointCentres = body.jointCentres;
  fitted.pose.rotations.assign(body.jointCentres.size(), Eigen::Quaterniond::Identity());
  fitted.provenance.assign(body.skin.positions.size(), Provenance::kGeneric);
  fitted.scanDistance.assign(body.skin.positions.size(), std::numeric_limits<float>::quiet_NaN());
  return fitted;
}

std::vector<animation::SkinInfluence> skinInfluences(const body::GenericBody& body) {
  std::vector<animation::SkinInfluence> influences(body.weights.size());
  for (std::size_t v = 0; v < influences.size(); ++v) {
    const body::SkinWeights& w = body.weights[v];
    for (int k = 0; k < body::kMaxInfluences; ++k) {
      const bool used = w.joints[k] >= 0 && w.weights[k] > 0;
      influences[v].joints[k] = used ? static_cast<std::uint16_t>(w.joints[k]) : 0;
      influences[v].weights[k] = used ? w.weights[k] : 0.0f;
    }
  }
  return influences;
}

namespace {

bool finite(const Vec3& p) {
  return std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z());
}

Error fieldError(const std::string& what) {
  return Error(ErrorCode::kInternal,
               "fitted body: " + what + " (a bug in the fitting stage that produced it; please report it)");
}

}  // namespace

Status checkFitted(const body::GenericBody& body, const FittedBody& fitted) {
  const std::size_t n = body.skin.positions.size();
  const std::size_t joints = body.jointCentres.size();
  if (fitted.restPositions.size() != n)
    return fieldError("restPositions has " + std::to_string(fitted.restPositions.size()) +
                      " entries, the generic body has " + std::to_string(n) + " vertices");
  if (fitted.restJointCentres.size() != joints)
    return fieldError("restJointCentres has " + std::to_string(fitted.restJointCentres.size()) +
                      " entries, expected " + std::to_string(joints));
  if (fitted.pose.rotations.size() != joints)
    return fieldError("pose has " + std::to_string(fitted.pose.rotations.size()) + " rotations, expected " +
                      std::to_string(joints));
  if (!fitted.provenance.empty() && fitted.provenance.size() != n)
    return fieldError("provenance has " + std::to_string(fitted.provenance.size()) + " entries, expected " +
                      std::to_string(n));
  if (!fitted.scanDistance.empty() && fitted.scanDistance.size() != n)
    return fieldError("scanDistance has " + std::to_string(fitted.scanDistance.size()) +
                      " entries, expected " + std::to_string(n));
  for (std::size_t v = 0; v < n; ++v)
    if (!finite(fitted.restPositions[v]))
      return fieldError("rest position of vertex " + std::to_string(v) + " is not finite");
  for (std::size_t j = 0; j < joints; ++j) {
    if (!finite(fitted.restJointCentres[j]))
      return fieldError("centre of joint " + std::to_string(j) + " is not finite");
    const Eigen::Quaterniond& q = fitted.pose.rotations[j];
    if (!std::isfinite(q.norm()) || std::abs(q.norm() - 1.0) > 1e-6)
      return fieldError("rotation of joint " + std::to_string(j) + " is not a unit quaternion");
  }
  if (!finite(fitted.pose.rootTranslation)) return fieldError("root translation is not finite");
  return {};
}

Result<std::vector<Eigen::Isometry3d>> captureJointWorld(const FittedBody& fitted) {
  const animation::Skeleton skeleton = animation::hanimSkeletonWithCentres(fitted.restJointCentres);
  return animation::evaluatePose(skeleton, fitted.pose);
}

Result<std::vector<Vec3>> captureJointCentres(const FittedBody& fitted) {
  STATION_ASSIGN_OR_RETURN(const std::vector<Eigen::Isometry3d> world, captureJointWorld(fitted));
  return animation::jointPositions(world);
}

Result<std::vector<Vec3>> capturePositions(const body::GenericBody& body, const FittedBody& fitted) {
  STATION_TRY(checkFitted(body, fitted));
  STATION_ASSIGN_OR_RETURN(const std::vector<Eigen::Isometry3d> world, captureJointWorld(fitted));
  const std::vector<animation::SkinInfluence> influences = skinInfluences(body);
  const animation::SkinBinding binding{fitted.restPositions, {}, influences, fitted.restJointCentres};
  animation::SkinnedVertices skinned;
  STATION_TRY(animation::skinLbs(binding, world, skinned));
  return std::move(skinned.positions);
}

Result<Mesh> captureMesh(const body::GenericBody& body, const FittedBody& fitted) {
  STATION_ASSIGN_OR_RETURN(std::vector<Vec3> positions, capturePositions(body, fitted));
  Mesh mesh;
  mesh.positions = std::move(positions);
  mesh.triangles = body.skin.triangles;
  mesh.uvs = body.skin.uvs;
  mesh.triangleGroup = body.triangleSegment;
  for (const hanim::JointDef& j : hanim::joints())
    mesh.groupNames.emplace_back(j.segment);
  mesh.normals = computeVertexNormals(mesh);
  return mesh;
}

Result<std::vector<Vec3>> restFromCapture(const body::GenericBody& body, const FittedBody& fitted,
                                          std::span<const Vec3> capture) {
  STATION_TRY(checkFitted(body, fitted));
  if (capture.size() != body.skin.positions.size())
    return fieldError("capture positions have " + std::to_string(capture.size()) + " entries, expected " +
                      std::to_string(body.skin.positions.size()));
  STATION_ASSIGN_OR_RETURN(const std::vector<Eigen::Isometry3d> world, captureJointWorld(fitted));
  const std::vector<Eigen::Isometry3d> skinT = animation::skinningTransforms(world, fitted.restJointCentres);
  const std::vector<animation::SkinInfluence> influences = skinInfluences(body);
  std::vector<Vec3> rest(capture.size());
  parallelFor(capture.size(), 512, [&](std::size_t begin, std::size_t end) {
    for (std::size_t v = begin; v < end; ++v) {
      Eigen::Matrix4d blended = Eigen::Matrix4d::Zero();
      double total = 0;
      for (int k = 0; k < 4; ++k) {
        const float w = influences[v].weights[k];
        if (w <= 0) continue;
        blended += double(w) * skinT[influences[v].joints[k]].matrix();
        total += w;
      }
      if (total <= 0) {
        rest[v] = capture[v];
        continue;
      }
      blended /= total;
      const Eigen::Matrix3d a = blended.topLeftCorner<3, 3>();
      rest[v] = a.inverse() * (capture[v] - blended.topRightCorner<3, 1>());
    }
  });
  return rest;
}

}  // namespace station::avatar
