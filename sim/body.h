#pragma once
// Reference bodies of the simulated booth: a mesh file, a posed/shaped MakeHuman body, or the built-in
// procedural visitor; placed in the H-Anim frame (metres, +Y up, facing +Z, feet on the floor y = 0).

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "core/image.h"
#include "core/mesh.h"
#include "core/result.h"
#include "sim/skeleton_pose.h"

namespace station::sim {

// What a surface point is made of; decides colour and how range heads fail on it.
enum class Material : std::uint8_t { kSkin, kShirt, kTrousers, kShoes, kHair };
// "skin", "shirt", ...
const char* materialName(Material material);

// A named point in the world frame (joint centre or landmark), metres.
struct NamedPoint {
  std::string name;
  Vec3 position = Vec3::Zero();
};

// A reference body ready to be scanned.
struct SimBody {
  Mesh mesh;                          // world frame, metres, with per-vertex colours
  std::vector<Material> materials;    // per vertex
  std::vector<NamedPoint> joints;     // true joint centres (H-Anim names where one exists); empty if unknown
  std::vector<NamedPoint> landmarks;  // true landmarks (top of head, heels, ...); may be empty
  Image<std::uint8_t> texture;        // optional RGB texture for the mesh UVs (empty = vertex colours)
  std::string description;            // where it came from, for logs and truth files
};

// Where the body comes from.
enum class BodySource { kBuiltin, kFile, kMakeHuman };

// Options of loadBody; mirrors the `sim.body` config section.
struct BodyOptions {
  BodySource source = BodySource::kBuiltin;  // builtin needs no data file
  std::filesystem::path path;                // kFile: mesh file (.obj .ply .stl .wrl .wrz .x3d)
  std::string units = "auto";                // kFile: auto, m, dm, cm, mm
  std::filesystem::path texture;             // kFile: optional RGB texture image for the mesh UVs
  std::filesystem::path makehumanDir;     // kMakeHuman: folder with base.obj, default.mhskel, .mhw, targets/
  std::string makehumanPreset = "base";   // kMakeHuman: base, male_average, female_average, ... (SOURCE.txt)
  std::map<std::string, double> targets;  // kMakeHuman: extra .target files (name without .target) -> weight
  std::vector<JointRotation> pose;        // kBuiltin/kMakeHuman: joint rotations
  bool hair = true;                       // paint dark hair on the top and back of the head
  double builtinHeightMetres = 1.70;      // kBuiltin: stature, metres, [1.2, 2.2]
  double builtinArmAbductionDeg = 35.0;  // kBuiltin: A-pose angle of the arms from the body, degrees, [0, 90]
  double builtinGridMetres = 0.016;      // kBuiltin: meshing grid step, metres, [0.004, 0.03]
};

// Loads, shapes, poses, places and colours a body. Errors name the file or option that is wrong.
Result<SimBody> loadBody(const BodyOptions& options);

// Places a mesh (already in metres) in the H-Anim frame: min y = 0, centred in x/z on the middle of the
// feet region. Returns the translation applied (also applied to points).
Vec3 placeOnFloor(Mesh& mesh, std::vector<NamedPoint>* points = nullptr);

// Checks that a mesh in metres plausibly is a standing person (height 0.5..2.5 m, not a box): errors name
// `what`.
Status checkPersonLike(const Mesh& mesh, const std::string& what);

// Assigns materials by height and position (for meshes without a skeleton) and colours the vertices that
// have no colour yet. Hair (when enabled) is the top and back of the head.
void assignMaterialsByShape(const Mesh& mesh, bool hair, std::vector<Material>& materials);
// The albedo of a material (deterministic, slightly varied per vertex index so photos are not flat).
Rgb8 materialColour(Material material, std::size_t vertex);
// Fills mesh.colours from materials (keeps existing colours when keepExisting is set and present).
void colourByMaterial(Mesh& mesh, const std::vector<Material>& materials, bool keepExisting);

// The built-in procedural visitor: about 1.70 m, A-pose, with skeleton, materials and colours.
Result<SimBody> makeBuiltinBody(const BodyOptions& options);

// A MakeHuman hm08 body with targets and pose applied (linear blend skinning), body group only.
Result<SimBody> makeMakeHumanBody(const BodyOptions& options);

}  // namespace station::sim
