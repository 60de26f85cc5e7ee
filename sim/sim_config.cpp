#include "sim/sim_config.h"

#include <cstdlib>

namespace station::sim {
namespace {

ConfigKey optionalDouble(const std::string& path, double min, double max, const std::string& unit,
                         const std::string& doc) {
  ConfigKey k;
  k.path = path;
  k.type = ConfigType::kDouble;
  k.min = min;
  k.max = max;
  k.unit = unit;
  k.doc = doc;
  return k;
}

ConfigKey list(const std::string& path, ConfigType type, const std::string& def, const std::string& unit,
               const std::string& doc) {
  ConfigKey k;
  k.path = path;
  k.type = type;
  k.defaultValue = def;
  k.unit = unit;
  k.doc = doc;
  return k;
}

Result<Eigen::Vector3d> vec3(const Config& c, const std::string& key) {
  const std::vector<double> v = c.getDoubleList(key);
  if (v.size() != 3) {
    return Error(ErrorCode::kInvalidArgument,
                 key + ": needs exactly three numbers [x, y, z], got " + std::to_string(v.size()));
  }
  return Eigen::Vector3d(v[0], v[1], v[2]);
}

Result<Rgb8> colour(const Config& c, const std::string& key) {
  const std::vector<double> v = c.getDoubleList(key);
  if (v.size() != 3 || *std::min_element(v.begin(), v.end()) < 0 ||
      *std::max_element(v.begin(), v.end()) > 255) {
    return Error(ErrorCode::kInvalidArgument, key + ": needs three numbers [r, g, b] in 0..255");
  }
  return Rgb8(static_cast<std::uint8_t>(v[0]), static_cast<std::uint8_t>(v[1]),
              static_cast<std::uint8_t>(v[2]));
}

std::filesystem::path resolvePath(const std::string& text, const std::filesystem::path& baseDir) {
  if (text.empty()) return {};
  std::filesystem::path p(text);
  return p.is_absolute() || baseDir.empty() ? p : baseDir / p;
}

Result<std::vector<JointRotation>> parsePose(const Config& config) {
  std::vector<JointRotation> pose;
  const YAML::Node node = config.node("sim.body.pose");
  if (!node.IsDefined() || node.IsNull()) return pose;
  for (const auto& entry : node) {
    JointRotation r;
    r.joint = entry.first.as<std::string>();
    const std::string key = "sim.body.pose." + r.joint;
    const YAML::Node& value = entry.second;
    try {
      if (value.IsScalar()) {
        r.single = true;
        r.angleDeg = value.as<double>();
      } else if (value.IsSequence() && value.size() == 3) {
        r.eulerDeg = Eigen::Vector3d(value[0].as<double>(), value[1].as<double>(), value[2].as<double>());
      } else {
        return Error(ErrorCode::kInvalidArgument,
                     key + ": give one angle in degrees or Euler degrees [x, y, z]");
      }
    } catch (const YAML::Exception&) {
      return Error(ErrorCode::kInvalidArgument, key + ": angles must be numbers (degrees)");
    }
    pose.push_back(r);
  }
  return pose;
}

}  // namespace

ConfigSchema simConfigSchema() {
  ConfigSchema s;
  s.addInt("sim.seed", 1, 0, std::numeric_limits<std::int64_t>::max(), "",
           "seed of every random choice of the simulation (same seed = bit-identical frames)");
  s.addEnum("sim.body.source", "builtin", {"builtin", "file", "makehuman"},
            "visitor: built-in procedural body, a mesh file, or a MakeHuman body shaped by targets");
  s.addString("sim.body.path", "", "mesh file of the visitor (source: file): .obj .ply .stl .wrl .wrz .x3d");
  s.addEnum("sim.body.units", "auto", {"auto", "m", "dm", "cm", "mm"}, "length unit of sim.body.path");
  s.addString("sim.body.texture", "", "optional RGB texture image for the mesh's UVs (source: file)");
  s.addBool("sim.body.hair", true, "dark hair on the top and back of the head (range heads lose it)");
  s.add({"sim.body.pose",
         ConfigType::kMap,
         "",
         -INFINITY,
         INFINITY,
         {},
         "deg",
         "joint rotations: name: angle about the joint's axis, or [x, y, z] Euler degrees (sim/README.md)"});
  s.addString("sim.body.makehuman.dir", "",
              "folder with base.obj, default.mhskel, default_weights.mhw, targets/ (empty: "
              "$STATION_DATA_DIR/bodies/makehuman)");
  s.addEnum(
      "sim.body.makehuman.preset", "base",
      {"base", "male_average", "female_average", "male_heavy_short", "female_slim_tall", "female_heavy"},
      "MakeHuman body recipe (bodies/makehuman/SOURCE.txt)");
  s.add({"sim.body.makehuman.targets",
         ConfigType::kMap,
         "",
         -INFINITY,
         INFINITY,
         {},
         "",
         "extra targets: file name without .target -> weight in [-2, 2]"});
  s.addDouble("sim.body.builtin.height", 1.70, 1.2, 2.2, "m", "stature of the built-in visitor");
  s.addDouble("sim.body.builtin.arm_deg", 35.0, 0.0, 90.0, "deg", "A-pose: arms' angle from the body");
  s.addDouble("sim.body.builtin.grid", 0.016, 0.004, 0.03, "m", "meshing grid step of the built-in visitor");

  s.addEnum("sim.rig.preset", "towers8x2", {"none", "towers4x2", "towers8x2", "turntable"},
            "range heads: 4 or 8 towers with one head per height, or one tower and a turntable");
  s.addDouble("sim.rig.radius", 1.3, 0.5, 5.0, "m", "distance of the towers from the booth axis");
  s.add(list("sim.rig.heights", ConfigType::kDoubleList, "[0.55, 1.35]", "m", "head heights on each tower"));
  s.addInt("sim.rig.turntable_steps", 12, 1, 360, "", "turntable preset: views per turn");
  s.addInt("sim.rig.width", 640, 16, 8192, "px", "range head image width");
  s.addInt("sim.rig.height", 480, 16, 8192, "px", "range head image height");
  s.addDouble("sim.rig.hfov_deg", 58.0, 1.0, 169.0, "deg", "range head horizontal field of view");
  s.addDouble("sim.rig.min_range", 0.4, 0.0, 50.0, "m", "range heads' nearest distance");
  s.addDouble("sim.rig.max_range", 3.0, 0.01, 100.0, "m", "range heads' farthest distance");
  s.add({"sim.rig.heads[].name",
         ConfigType::kString,
         "",
         -INFINITY,
         INFINITY,
         {},
         "",
         "unique head name",
         true});
  s.add(list("sim.rig.heads[].position", ConfigType::kDoubleList, "", "m",
             "head centre [x, y, z] in the world"));
  s.add(list("sim.rig.heads[].target", ConfigType::kDoubleList, "[0, 1, 0]", "m", "point the head looks at"));
  s.add(optionalDouble("sim.rig.heads[].hfov_deg", 1.0, 169.0, "deg",
                       "field of view (default: sim.rig.hfov_deg)"));
  s.add(optionalDouble("sim.rig.heads[].min_range", 0.0, 50.0, "m",
                       "nearest distance (default: sim.rig.min_range)"));
  s.add(optionalDouble("sim.rig.heads[].max_range", 0.01, 100.0, "m",
                       "farthest distance (default: sim.rig.max_range)"));
  s.addBool("sim.rig.photos", true,
            "add the six photo cameras (body front/left/right/back, face front/side)");
  s.addInt("sim.rig.photo_width", 1280, 16, 16384, "px", "photo width");
  s.addInt("sim.rig.photo_height", 960, 16, 16384, "px", "photo height");
  s.addDouble("sim.rig.photo_distance", 3.0, 1.0, 20.0, "m", "body cameras' distance from the booth axis");
  s.addDouble("sim.rig.frame_height", 2.0, 1.0, 3.0, "m",
              "tallest visitor the body cameras frame (from 0.1 m below the floor to 5 cm above the head)");
  s.add(list("sim.rig.backdrop", ConfigType::kDoubleList, "[236, 238, 240]", "",
             "booth wall colour [r, g, b]"));

  s.addEnum("sim.noise.preset", "structured-light", {"ideal", "structured-light", "tof", "harsh"},
            "degradation preset (sim/README.md); the keys below override single parameters");
  s.add(optionalDouble("sim.noise.axial_sigma_base_m", 0, 0.1, "m", "axial noise sigma at zero depth"));
  s.add(
      optionalDouble("sim.noise.axial_sigma_per_m2", 0, 0.1, "1/m", "axial sigma growth with depth squared"));
  s.add(optionalDouble("sim.noise.lateral_jitter_px", 0, 10, "px", "sigma of lateral jitter"));
  s.add(optionalDouble("sim.noise.quantization_m", 0.001, 0.1, "m", "depth step"));
  s.add(optionalDouble("sim.noise.grazing_start_deg", 0, 90, "deg", "incidence angle where dropout starts"));
  s.add(optionalDouble("sim.noise.grazing_full_deg", 0, 90, "deg", "incidence angle beyond which all drops"));
  s.add(optionalDouble("sim.noise.blobs_per_frame", 0, 100, "", "mean number of dropout blobs per frame"));
  s.add(optionalDouble("sim.noise.blob_radius_min_px", 0, 500, "px", "smallest blob radius"));
  s.add(optionalDouble("sim.noise.blob_radius_max_px", 0, 500, "px", "largest blob radius"));
  s.add(optionalDouble("sim.noise.hair_dropout", 0, 1, "", "probability of no return on hair"));
  s.add(optionalDouble("sim.noise.dark_dropout", 0, 1, "", "probability of no return on dark surfaces"));
  s.add(optionalDouble("sim.noise.dark_luminance", 0, 255, "",
                       "albedo luminance under which a surface is dark"));
  s.add(
      optionalDouble("sim.noise.flying_pixels", 0, 1, "", "probability that a pixel at a depth edge flies"));
  s.add(optionalDouble("sim.noise.edge_jump_m", 0, 10, "m", "depth step that makes an edge"));
  s.add(optionalDouble("sim.noise.flying_max_m", 0, 10, "m", "farthest a flying pixel lands behind an edge"));
  return s;
}

Result<SimOptions> simOptionsFromConfig(const Config& c, const std::filesystem::path& baseDir) {
  SimOptions o;
  o.seed = static_cast<std::uint64_t>(c.getInt("sim.seed"));
  BodyOptions& b = o.body;
  const std::string source = c.getString("sim.body.source");
  b.source = source == "file" ? BodySource::kFile
                              : (source == "makehuman" ? BodySource::kMakeHuman : BodySource::kBuiltin);
  b.path = resolvePath(c.getString("sim.body.path"), baseDir);
  if (b.source == BodySource::kFile && b.path.empty()) {
    return Error(ErrorCode::kInvalidArgument, "sim.body.path: required when sim.body.source is file");
  }
  b.units = c.getString("sim.body.units");
  b.texture = resolvePath(c.getString("sim.body.texture"), baseDir);
  b.hair = c.getBool("sim.body.hair");
  STATION_ASSIGN_OR_RETURN(b.pose, parsePose(c));
  b.makehumanDir = resolvePath(c.getString("sim.body.makehuman.dir"), baseDir);
  if (b.makehumanDir.empty()) {
    if (const char* env = std::getenv("STATION_DATA_DIR"); env && *env) {
      b.makehumanDir = std::filesystem::path(env) / "bodies" / "makehuman";
    }
  }
  b.makehumanPreset = c.getString("sim.body.makehuman.preset");
  const YAML::Node targets = c.node("sim.body.makehuman.targets");
  if (targets.IsDefined() && targets.IsMap()) {
    for (const auto& entry : targets) {
      const std::string name = entry.first.as<std::string>();
      try {
        b.targets[name] = entry.second.as<double>();
      } catch (const YAML::Exception&) {
        return Error(ErrorCode::kInvalidArgument,
                     "sim.body.makehuman.targets." + name + ": weight must be a number");
      }
    }
  }
  b.builtinHeightMetres = c.getDouble("sim.body.builtin.height");
  b.builtinArmAbductionDeg = c.getDouble("sim.body.builtin.arm_deg");
  b.builtinGridMetres = c.getDouble("sim.body.builtin.grid");

  RigOptions& r = o.rig;
  STATION_ASSIGN_OR_RETURN(r.preset, parseRigPreset(c.getString("sim.rig.preset")));
  r.towerRadiusMetres = c.getDouble("sim.rig.radius");
  r.headHeightsMetres = c.getDoubleList("sim.rig.heights");
  r.turntableSteps = static_cast<int>(c.getInt("sim.rig.turntable_steps"));
  r.width = static_cast<int>(c.getInt("sim.rig.width"));
  r.height = static_cast<int>(c.getInt("sim.rig.height"));
  r.horizontalFovDeg = c.getDouble("sim.rig.hfov_deg");
  r.minRangeMetres = c.getDouble("sim.rig.min_range");
  r.maxRangeMetres = c.getDouble("sim.rig.max_range");
  // Config::size() throws on an absent key (core/config.cpp lookup returns a zombie node), so look first.
  const std::size_t headCount = c.node("sim.rig.heads").IsDefined() ? c.size("sim.rig.heads") : 0;
  for (std::size_t i = 0; i < headCount; ++i) {
    const Config h = c.item("sim.rig.heads", i);
    const std::string where = "sim.rig.heads[" + std::to_string(i) + "]";
    if (!h.has("position")) return Error(ErrorCode::kInvalidArgument, where + ".position: required");
    auto position = vec3(h, "position");
    if (!position) return position.error().withContext(where);
    auto target = vec3(h, "target");
    if (!target) return target.error().withContext(where);
    r.extraHeads.push_back(makeHead(h.getString("name"), *position, *target, r.width, r.height,
                                    h.has("hfov_deg") ? h.getDouble("hfov_deg") : r.horizontalFovDeg,
                                    h.has("min_range") ? h.getDouble("min_range") : r.minRangeMetres,
                                    h.has("max_range") ? h.getDouble("max_range") : r.maxRangeMetres));
  }
  r.photos = c.getBool("sim.rig.photos");
  r.photoWidth = static_cast<int>(c.getInt("sim.rig.photo_width"));
  r.photoHeight = static_cast<int>(c.getInt("sim.rig.photo_height"));
  r.photoDistanceMetres = c.getDouble("sim.rig.photo_distance");
  r.bodyHeightMetres = c.getDouble("sim.rig.frame_height");
  STATION_ASSIGN_OR_RETURN(r.backdrop, colour(c, "sim.rig.backdrop"));

  o.noisePreset = c.getString("sim.noise.preset");
  STATION_ASSIGN_OR_RETURN(o.noise, noisePreset(o.noisePreset));
  NoiseOptions& n = o.noise;
  auto set = [&](const char* key, double& field) {
    const std::string path = std::string("sim.noise.") + key;
    if (c.has(path)) field = c.getDouble(path);
  };
  set("axial_sigma_base_m", n.axialSigmaBaseMetres);
  set("axial_sigma_per_m2", n.axialSigmaPerMetre2);
  set("lateral_jitter_px", n.lateralJitterPx);
  set("quantization_m", n.quantizationMetres);
  set("grazing_start_deg", n.grazingStartDeg);
  set("grazing_full_deg", n.grazingFullDeg);
  set("blobs_per_frame", n.blobsPerFrame);
  set("blob_radius_min_px", n.blobRadiusMinPx);
  set("blob_radius_max_px", n.blobRadiusMaxPx);
  set("hair_dropout", n.hairDropout);
  set("dark_dropout", n.darkDropout);
  set("dark_luminance", n.darkLuminance);
  set("flying_pixels", n.flyingPixelProbability);
  set("edge_jump_m", n.edgeJumpMetres);
  set("flying_max_m", n.flyingMaxMetres);
  STATION_TRY(validateNoise(n));
  return o;
}

}  // namespace station::sim
