#pragma once
// Exporters of a fitted (or the generic) avatar: H-Anim 1.1 VRML97 (.wrl), X3D 4 / HAnim 2.0 (.x3d),
// glTF 2.0 binary (.glb), and PLY/OBJ of the body in any pose. Every export carries the generic body
// version. The skin is written in the H-Anim default pose (every joint at identity); motion is written as
// interpolators (VRML/X3D) or animation channels (glTF) of local joint rotations plus root translation.

#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "core/image.h"
#include "core/mesh.h"
#include "core/result.h"
#include "fitting/animation/motion.h"
#include "fitting/animation/skeleton.h"
#include "fitting/animation/skinning.h"
#include "fitting/body/generic_body.h"

namespace station::exporter {

// One avatar to export: the generic structure plus this visitor's positions, joints and appearance.
struct AvatarExport {
  const body::GenericBody* structure = nullptr;  // required: vertex order, triangles, weights, sites, UVs
  std::vector<Vec3> positions;  // skin in the default pose, metres, one per structure vertex; empty = generic
  std::vector<Vec3> jointCentres;   // 71 joint centres in the default pose, metres; empty = generic
  std::vector<Rgb8> vertexColours;  // optional, one per vertex
  const Image<std::uint8_t>* texture = nullptr;  // optional RGB atlas on the structure's UV layout
  const animation::Motion* motion = nullptr;     // optional clip on H-Anim joint names
  // Optional named pose (one frame, e.g. the capture pose): the .glb carries it as a second animation named
  // after the motion (a held pose); the .wrl/.x3d carry only `motion`.
  const animation::Motion* pose = nullptr;
  std::string name = "avatar";                            // humanoid name (letters, digits, '_' and '-')
  std::vector<std::pair<std::string, std::string>> info;  // extra key=value info strings
};

// Options shared by the VRML97 and X3D writers.
struct SceneExportOptions {
  std::string textureUrl;  // URL of the texture image relative to the file; empty = "<file stem>.png"
  bool viewpoint = true;   // write a Viewpoint that frames the whole body (and its motion)
  // X3D only: write skinNormal (default-pose normals). Off by default: view3dscene 4.2 keeps them unrotated
  // while the skin moves (a turned body renders dark); without them viewers compute normals from the skin.
  bool skinNormals = false;
};

// Options of the glTF writer.
struct GlbExportOptions {
  bool hanim2Names = true;  // name joint nodes with HAnim 2.0 names (false: H-Anim 1.1 names)
};

// H-Anim 1.1 VRML97 text: PROTOs, Humanoid / Joint / Segment / Site, one IndexedFaceSet per segment in
// body coordinates, joints/segments/sites USE lists, info, TimeSensor + interpolators + ROUTEs.
Result<std::string> encodeWrl(const AvatarExport& avatar, const SceneExportOptions& options = {});
// X3D 4.0 XML with an HAnim 2.0 HAnimHumanoid: one skin whose coord USEs skinCoord, skinCoordIndex /
// skinCoordWeight on each joint, every joint in `joints`, sites, the motion as interpolators.
Result<std::string> encodeX3d(const AvatarExport& avatar, const SceneExportOptions& options = {});
// glTF 2.0 binary: skinned mesh (inverse bind matrices, joints named after H-Anim), animation channels,
// texture or vertex colours when present.
Result<std::string> encodeGlb(const AvatarExport& avatar, const GlbExportOptions& options = {});

// Writes encodeWrl atomically; with a texture also writes the PNG beside it (default "<stem>.png").
Status writeWrl(const std::filesystem::path& path, const AvatarExport& avatar,
                const SceneExportOptions& options = {});
// Writes encodeX3d atomically; with a texture also writes the PNG beside it (default "<stem>.png").
Status writeX3d(const std::filesystem::path& path, const AvatarExport& avatar,
                const SceneExportOptions& options = {});
// Writes encodeGlb atomically (the texture is embedded).
Status writeGlb(const std::filesystem::path& path, const AvatarExport& avatar,
                const GlbExportOptions& options = {});

// The skin in `pose` (rotations in hanimSkeleton() order, as from evaluatePose) as a Mesh with normals,
// per-vertex UVs, colours when given and one group per segment.
Result<Mesh> posedMesh(const AvatarExport& avatar, const animation::Pose& pose,
                       animation::SkinningMethod method = animation::SkinningMethod::kLinear);
// The skin at `seconds` into the avatar's motion (default pose when it has none).
Result<Mesh> posedMeshAt(const AvatarExport& avatar, double seconds,
                         animation::SkinningMethod method = animation::SkinningMethod::kLinear);
// Writes posedMesh as PLY (binary) or OBJ by the extension, atomically, with the body version in a comment.
Status writePosedMesh(const std::filesystem::path& path, const AvatarExport& avatar,
                      const animation::Pose& pose,
                      animation::SkinningMethod method = animation::SkinningMethod::kLinear);
// Writes posedMeshAt(seconds) as PLY or OBJ by the extension.
Status writePosedMeshAt(const std::filesystem::path& path, const AvatarExport& avatar, double seconds,
                        animation::SkinningMethod method = animation::SkinningMethod::kLinear);

// The generic body with the built-in default motion: the export every test and `station generic` starts from.
AvatarExport genericAvatar(const animation::Motion* motion = nullptr);

}  // namespace station::exporter
