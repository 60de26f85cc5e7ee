#include <cmath>

#include "core/fs.h"
#include "core/log.h"
#include "core/meshio/mesh_io.h"
#include "fitting/avatar/avatar.h"
#include "fitting/export/export_internal.h"
#include "fitting/hanim/hanim.h"

namespace station::exporter {

Result<Mesh> posedMesh(const AvatarExport& avatar, const animation::Pose& pose,
                       animation::SkinningMethod method) {
  STATION_ASSIGN_OR_RETURN(detail::Model model, detail::prepareModel(avatar));
  const body::GenericBody& b = *model.body;
  const animation::Skeleton skeleton = animation::hanimSkeletonWithCentres(model.centres);
  STATION_ASSIGN_OR_RETURN(const std::vector<Eigen::Isometry3d> world,
                           animation::evaluatePose(skeleton, pose));
  const std::vector<animation::SkinInfluence> influences = station::avatar::skinInfluences(b);
  animation::SkinBinding binding{model.positions, model.normals, influences, model.centres};
  animation::SkinnedVertices skinned;
  STATION_TRY(animation::skin(binding, world, method, skinned));
  Mesh mesh;
  mesh.positions = std::move(skinned.positions);
  mesh.normals = std::move(skinned.normals);
  mesh.triangles = b.skin.triangles;
  mesh.uvs = b.skin.uvs;
  mesh.colours = model.colours;
  mesh.triangleGroup = b.triangleSegment;
  for (const hanim::JointDef& j : hanim::joints())
    mesh.groupNames.emplace_back(j.segment);
  return mesh;
}

Result<Mesh> posedMeshAt(const AvatarExport& avatar, double seconds, animation::SkinningMethod method) {
  const animation::Skeleton& skeleton = animation::hanimSkeleton();
  if (!avatar.motion) return posedMesh(avatar, animation::identityPose(skeleton), method);
  if (!std::isfinite(seconds)) return Error(ErrorCode::kInvalidArgument, "export: pose time is not finite");
  if (Status s = avatar.motion->check(); !s) return s.error().withContext("export: motion");
  if (avatar.motion->frameCount == 0) return posedMesh(avatar, animation::identityPose(skeleton), method);
  const animation::Pose motionPose = animation::samplePose(*avatar.motion, seconds);
  return posedMesh(avatar, animation::poseForSkeleton(*avatar.motion, motionPose, skeleton), method);
}

namespace {

// The encoded mesh with the generic body version in a comment that PLY and OBJ readers skip.
Status writeVersioned(const std::filesystem::path& path, const Mesh& mesh, int version) {
  STATION_ASSIGN_OR_RETURN(const MeshFormat format, meshFormatFromPath(path));
  const std::string comment = "generic body version " + std::to_string(version);
  std::string data;
  if (format == MeshFormat::kPly) {
    data = encodePly(mesh);
    // PLY comments belong in the header, right after the format line.
    const std::size_t formatLine = data.find("format ");
    const std::size_t eol = formatLine == std::string::npos ? std::string::npos : data.find('\n', formatLine);
    if (eol == std::string::npos)
      return Error(ErrorCode::kInternal, "export: encodePly wrote no format line");
    data.insert(eol + 1, "comment " + comment + "\n");
  } else if (format == MeshFormat::kObj) {
    data = "# " + comment + "\n" + encodeObj(mesh);
  } else {
    return Error(ErrorCode::kUnsupported,
                 "export: posed meshes are written as .ply or .obj, not " + path.extension().string());
  }
  STATION_TRY(writeFileAtomic(path, data));
  logger("export")->info("wrote {} ({} vertices, {})", path.string(), mesh.vertexCount(),
                         meshFormatName(format));
  return ok();
}

}  // namespace

Status writePosedMesh(const std::filesystem::path& path, const AvatarExport& avatar,
                      const animation::Pose& pose, animation::SkinningMethod method) {
  STATION_ASSIGN_OR_RETURN(const Mesh mesh, posedMesh(avatar, pose, method));
  return writeVersioned(path, mesh, avatar.structure->version);
}

Status writePosedMeshAt(const std::filesystem::path& path, const AvatarExport& avatar, double seconds,
                        animation::SkinningMethod method) {
  STATION_ASSIGN_OR_RETURN(const Mesh mesh, posedMeshAt(avatar, seconds, method));
  return writeVersioned(path, mesh, avatar.structure->version);
}

}  // namespace station::exporter
