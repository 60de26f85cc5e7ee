// MakeHuman hm08 bodies: base.obj + macro targets, joints as means of vertex groups (default.mhskel), linear
// blend skinning with default_weights.mhw, then the `body` group alone, in metres (the files are decimetres).
#include <nlohmann/json.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>

#include "core/fs.h"
#include "core/log.h"
#include "core/meshio/mesh_io.h"
#include "sim/body.h"

namespace station::sim {
namespace {

constexpr double kMetresPerDecimetre = 0.1;

// The recipes of the derived bodies in bodies/makehuman/SOURCE.txt.
Result<std::vector<std::pair<std::string, double>>> presetTargets(const std::string& preset) {
  using List = std::vector<std::pair<std::string, double>>;
  if (preset == "base") return List{};
  if (preset == "male_average") {
    return List{{"caucasian-male-young", 1.0}, {"universal-male-young-averagemuscle-averageweight", 1.0}};
  }
  if (preset == "female_average") {
    return List{{"caucasian-female-young", 1.0}, {"universal-female-young-averagemuscle-averageweight", 1.0}};
  }
  if (preset == "male_heavy_short") {
    return List{{"african-male-young", 1.0},
                {"universal-male-young-averagemuscle-maxweight", 1.0},
                {"male-young-averagemuscle-maxweight-minheight", 0.5}};
  }
  if (preset == "female_slim_tall") {
    return List{{"asian-female-young", 1.0},
                {"universal-female-young-minmuscle-minweight", 1.0},
                {"female-young-minmuscle-minweight-maxheight", 0.5}};
  }
  if (preset == "female_heavy") {
    return List{{"caucasian-female-young", 1.0}, {"universal-female-young-averagemuscle-maxweight", 1.0}};
  }
  return Error(
      ErrorCode::kInvalidArgument,
      "sim.body.makehuman.preset: unknown preset '" + preset +
          "'; allowed: base, male_average, female_average, male_heavy_short, female_slim_tall, female_heavy");
}

// Adds weight * offsets of a .target file ("index dx dy dz" lines, '#' comments) to the positions.
Status applyTarget(const std::filesystem::path& path, double weight, std::vector<Vec3>& positions) {
  STATION_ASSIGN_OR_RETURN(std::string text, readFile(path));
  std::size_t pos = 0;
  int lineNo = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    std::string_view line(text.data() + pos, end - pos);
    pos = end + 1;
    ++lineNo;
    while (!line.empty() && (line.back() == '\r' || line.back() == ' '))
      line.remove_suffix(1);
    if (line.empty() || line.front() == '#') continue;
    long index = -1;
    double d[3];
    const char* p = line.data();
    const char* last = line.data() + line.size();
    auto r = std::from_chars(p, last, index);
    bool good = r.ec == std::errc();
    p = r.ptr;
    for (int k = 0; k < 3 && good; ++k) {
      while (p < last && *p == ' ')
        ++p;
      auto rd = std::from_chars(p, last, d[k]);
      good = rd.ec == std::errc();
      p = rd.ptr;
    }
    if (!good || index < 0 || static_cast<std::size_t>(index) >= positions.size()) {
      return Error(ErrorCode::kParse, path.string() + ":" + std::to_string(lineNo) +
                                          ": expected 'index dx dy dz' with index below " +
                                          std::to_string(positions.size()));
    }
    positions[static_cast<std::size_t>(index)] += weight * Vec3(d[0], d[1], d[2]);
  }
  return ok();
}

Result<nlohmann::json> readJson(const std::filesystem::path& path) {
  STATION_ASSIGN_OR_RETURN(std::string text, readFile(path));
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    return Error(ErrorCode::kParse, path.string() + ": not valid JSON: " + e.what());
  }
}

// Pose names -> MakeHuman bones (and the child bone that gives the elbow axis). Documented in sim/README.md.
std::vector<PoseJointMap> makehumanPoseMap() {
  std::vector<PoseJointMap> map = {{"humanoid_root", "root", ""},
                                   {"vl5", "spine03", ""},
                                   {"vc7", "neck01", ""},
                                   {"skullbase", "head", ""}};
  for (const char* side : {"L", "R"}) {
    const std::string s = side;
    const std::string pre = s == "L" ? "l_" : "r_";
    map.push_back({pre + "shoulder", "upperarm01." + s, ""});
    map.push_back({pre + "elbow", "lowerarm01." + s, "wrist." + s});
    map.push_back({pre + "wrist", "wrist." + s, ""});
    map.push_back({pre + "hip", "upperleg01." + s, ""});
    map.push_back({pre + "knee", "lowerleg01." + s, ""});
    map.push_back({pre + "ankle", "foot." + s, ""});
  }
  return map;
}

// Clothing from the bone that moves a vertex most.
Material materialForBone(const std::string& bone) {
  auto starts = [&](const char* prefix) { return bone.rfind(prefix, 0) == 0; };
  if (starts("upperarm") || starts("shoulder") || starts("clavicle") || starts("spine") || starts("breast")) {
    return Material::kShirt;
  }
  if (starts("root") || starts("pelvis") || starts("upperleg") || starts("lowerleg"))
    return Material::kTrousers;
  if (starts("foot") || starts("toe")) return Material::kShoes;
  return Material::kSkin;
}

}  // namespace

Result<SimBody> makeMakeHumanBody(const BodyOptions& options) {
  const std::filesystem::path& dir = options.makehumanDir;
  if (dir.empty()) {
    return Error(ErrorCode::kInvalidArgument,
                 "sim.body.makehuman.dir is empty: name the folder with base.obj, default.mhskel, "
                 "default_weights.mhw and targets/");
  }
  STATION_ASSIGN_OR_RETURN(Mesh base, readMesh(dir / "base.obj"));
  if (!base.hasGroups()) return Error(ErrorCode::kParse, (dir / "base.obj").string() + ": has no groups");
  STATION_ASSIGN_OR_RETURN(auto recipe, presetTargets(options.makehumanPreset));
  for (const auto& [name, weight] : options.targets)
    recipe.emplace_back(name, weight);
  for (const auto& [name, weight] : recipe) {
    if (!std::isfinite(weight) || std::abs(weight) > 2.0) {
      return Error(ErrorCode::kInvalidArgument,
                   "sim.body.makehuman.targets." + name + ": weight must be within [-2, 2]");
    }
    std::filesystem::path path = dir / "targets" / (name + ".target");
    if (!std::filesystem::exists(path)) {
      return Error(ErrorCode::kNotFound, "sim.body.makehuman.targets." + name + ": no file " + path.string());
    }
    STATION_TRY(applyTarget(path, weight, base.positions));
  }

  const std::filesystem::path skelPath = dir / "default.mhskel";
  STATION_ASSIGN_OR_RETURN(nlohmann::json skel, readJson(skelPath));
  const std::filesystem::path weightsPath = dir / "default_weights.mhw";
  STATION_ASSIGN_OR_RETURN(nlohmann::json weightsJson, readJson(weightsPath));
  Skeleton skeleton;
  std::vector<std::string> boneOrder;
  try {
    const auto& bones = skel.at("bones");
    const auto& jointGroups = skel.at("joints");
    auto jointPosition = [&](const std::string& name) -> Result<Vec3> {
      if (!jointGroups.contains(name)) {
        return Error(ErrorCode::kParse, skelPath.string() + ": joint group '" + name + "' is missing");
      }
      Vec3 sum = Vec3::Zero();
      std::size_t n = 0;
      for (const auto& v : jointGroups.at(name)) {
        const std::size_t i = v.get<std::size_t>();
        if (i >= base.positions.size()) {
          return Error(ErrorCode::kParse, skelPath.string() + ": joint '" + name + "' names vertex " +
                                              std::to_string(i) + " beyond base.obj");
        }
        sum += base.positions[i];
        ++n;
      }
      if (n == 0)
        return Error(ErrorCode::kParse, skelPath.string() + ": joint group '" + name + "' is empty");
      return Vec3(sum / static_cast<double>(n));
    };
    // Parents first: repeatedly add bones whose parent is already in.
    std::vector<std::string> pending;
    for (auto it = bones.begin(); it != bones.end(); ++it)
      pending.push_back(it.key());
    while (!pending.empty()) {
      std::vector<std::string> next;
      for (const std::string& name : pending) {
        const auto& bone = bones.at(name);
        const std::string parent = bone.at("parent").is_null() ? "" : bone.at("parent").get<std::string>();
        if (!parent.empty() && skeleton.find(parent) < 0) {
          next.push_back(name);
          continue;
        }
        STATION_ASSIGN_OR_RETURN(Vec3 head, jointPosition(bone.at("head").get<std::string>()));
        skeleton.add(name, parent, head);
      }
      if (next.size() == pending.size()) {
        return Error(ErrorCode::kParse,
                     skelPath.string() + ": bone '" + next.front() + "' has a missing parent");
      }
      pending = std::move(next);
    }
  } catch (const nlohmann::json::exception& e) {
    return Error(ErrorCode::kParse, skelPath.string() + ": unexpected structure: " + e.what());
  }

  STATION_ASSIGN_OR_RETURN(SkeletonPose pose,
                           poseSkeleton(skeleton, options.pose, makehumanPoseMap(), "sim.body.pose"));

  // Linear blend skinning with weights normalised per vertex; unweighted vertices stay put.
  const std::size_t n = base.positions.size();
  std::vector<Vec3> skinned(n, Vec3::Zero());
  std::vector<double> total(n, 0.0);
  std::vector<double> bestWeight(n, 0.0);
  std::vector<int> bestBone(n, -1);
  try {
    for (auto it = weightsJson.at("weights").begin(); it != weightsJson.at("weights").end(); ++it) {
      const int bone = skeleton.find(it.key());
      if (bone < 0) continue;
      const Eigen::Affine3d& g = pose.worldFromRest(bone);
      for (const auto& pair : it.value()) {
        const std::size_t i = pair.at(0).get<std::size_t>();
        const double w = pair.at(1).get<double>();
        if (i >= n || !(w > 0)) continue;
        skinned[i] += w * (g * base.positions[i]);
        total[i] += w;
        if (w > bestWeight[i]) {
          bestWeight[i] = w;
          bestBone[i] = bone;
        }
      }
    }
  } catch (const nlohmann::json::exception& e) {
    return Error(ErrorCode::kParse, weightsPath.string() + ": unexpected structure: " + e.what());
  }
  for (std::size_t i = 0; i < n; ++i)
    skinned[i] = total[i] > 0 ? Vec3(skinned[i] / total[i]) : base.positions[i];

  // Keep the body group, vertices numbered in order of first use (= base_body_only.obj order).
  int bodyGroup = -1;
  for (std::size_t g = 0; g < base.groupNames.size(); ++g) {
    if (base.groupNames[g] == "body") bodyGroup = static_cast<int>(g);
  }
  if (bodyGroup < 0) return Error(ErrorCode::kParse, (dir / "base.obj").string() + ": no group 'body'");
  SimBody body;
  std::vector<std::int64_t> remap(n, -1);
  std::vector<std::size_t> original;
  for (std::size_t t = 0; t < base.triangleCount(); ++t) {
    if (base.triangleGroup[t] != bodyGroup) continue;
    Tri tri;
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t v = base.triangles[t][k];
      if (remap[v] < 0) {
        remap[v] = static_cast<std::int64_t>(original.size());
        original.push_back(v);
      }
      tri[k] = static_cast<std::uint32_t>(remap[v]);
    }
    body.mesh.triangles.push_back(tri);
  }
  for (std::size_t v : original) {
    body.mesh.positions.push_back(kMetresPerDecimetre * skinned[v]);
    const std::string bone = bestBone[v] < 0 ? "" : skeleton.joints()[bestBone[v]].name;
    body.materials.push_back(materialForBone(bone));
  }
  if (base.hasUvs()) {
    for (std::size_t v : original)
      body.mesh.uvs.push_back(base.uvs[v]);
  }
  for (const PoseJointMap& entry : makehumanPoseMap()) {
    body.joints.push_back({entry.poseName, kMetresPerDecimetre * pose.position(entry.joint)});
  }
  std::string recipeText;
  for (const auto& [name, weight] : recipe)
    recipeText += " " + name + "(" + std::to_string(weight) + ")";
  body.description =
      "MakeHuman hm08 " + options.makehumanPreset + (recipeText.empty() ? "" : " +" + recipeText);
  logger("sim")->debug("makehuman body: {} vertices, {} triangles, {} bones", body.mesh.vertexCount(),
                       body.mesh.triangleCount(), skeleton.joints().size());
  return body;
}

}  // namespace station::sim
