// Exporters: structure of the encoded .wrl / .x3d / .glb, read back through our own readers and parsers.
// Real clients (X_ITE, view3dscene, the glTF validator, three.js) check the same files in the viewer tests.

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <pugixml.hpp>

#include <cstring>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include "core/fs.h"
#include "core/meshio/mesh_io.h"
#include "fitting/animation/default_motion.h"
#include "fitting/export/export.h"
#include "fitting/hanim/hanim.h"
#include "tests/support/test_data.h"

namespace station::exporter {
namespace {

using nlohmann::json;

const animation::Motion& walk() {
  static const animation::Motion motion = *animation::defaultMotion();
  return motion;
}

// DEF names in document order, and every USE that names a DEF not seen before it.
struct DefUseScan {
  std::vector<std::string> defs;
  std::vector<std::string> useBeforeDef;
  std::multiset<std::string> uses;
};

DefUseScan scanDefUse(const std::string& text, const std::regex& def, const std::regex& use) {
  DefUseScan scan;
  std::map<std::size_t, std::pair<bool, std::string>> events;  // offset -> (isDef, name)
  for (auto it = std::sregex_iterator(text.begin(), text.end(), def); it != std::sregex_iterator(); ++it) {
    events[static_cast<std::size_t>(it->position())] = {true, (*it)[1]};
  }
  for (auto it = std::sregex_iterator(text.begin(), text.end(), use); it != std::sregex_iterator(); ++it) {
    events[static_cast<std::size_t>(it->position())] = {false, (*it)[1]};
  }
  std::set<std::string> seen;
  for (const auto& [offset, e] : events) {
    if (e.first) {
      scan.defs.push_back(e.second);
      seen.insert(e.second);
    } else {
      scan.uses.insert(e.second);
      if (!seen.count(e.second)) scan.useBeforeDef.push_back(e.second);
    }
  }
  return scan;
}

std::size_t countOf(const std::string& text, const std::string& needle) {
  std::size_t n = 0;
  for (std::size_t p = text.find(needle); p != std::string::npos; p = text.find(needle, p + 1))
    ++n;
  return n;
}

// Every read-back vertex lies on a body vertex, and every body vertex is read back (within `tol` metres).
void expectSamePointSet(const std::vector<Vec3>& expected, const Mesh& read, double tol) {
  std::map<std::tuple<long, long, long>, std::vector<std::size_t>> grid;
  const double cell = 1e-3;
  auto key = [&](const Vec3& p) {
    return std::make_tuple(std::lround(p.x() / cell), std::lround(p.y() / cell), std::lround(p.z() / cell));
  };
  for (std::size_t i = 0; i < expected.size(); ++i)
    grid[key(expected[i])].push_back(i);
  std::vector<bool> hit(expected.size(), false);
  std::size_t unmatched = 0;
  for (const Vec3& p : read.positions) {
    bool found = false;
    const auto [kx, ky, kz] = key(p);
    for (long dx = -1; dx <= 1 && !found; ++dx) {
      for (long dy = -1; dy <= 1 && !found; ++dy) {
        for (long dz = -1; dz <= 1 && !found; ++dz) {
          auto it = grid.find({kx + dx, ky + dy, kz + dz});
          if (it == grid.end()) continue;
          for (std::size_t i : it->second) {
            if ((expected[i] - p).norm() <= tol) {
              hit[i] = true;
              found = true;
              break;
            }
          }
        }
      }
    }
    if (!found) ++unmatched;
  }
  EXPECT_EQ(unmatched, 0u);
  EXPECT_EQ(std::count(hit.begin(), hit.end(), false), 0);
}

// A visibly non-generic avatar: the generic skin stretched, so a test cannot pass on generic data by chance.
AvatarExport stretchedAvatar(const animation::Motion* motion) {
  AvatarExport a = genericAvatar(motion);
  a.name = "visitor_7";
  for (const Vec3& p : a.structure->skin.positions)
    a.positions.push_back(Vec3(1.05 * p.x(), 1.02 * p.y(), p.z()));
  for (const Vec3& c : a.structure->jointCentres)
    a.jointCentres.push_back(Vec3(1.05 * c.x(), 1.02 * c.y(), c.z()));
  a.info.push_back({"gender", "unknown"});
  return a;
}

// ---------------------------------------------------------------------------------------------- VRML97

TEST(ExportWrl, StructureListsAndDefBeforeUse) {
  const AvatarExport avatar = stretchedAvatar(&walk());
  const Result<std::string> text = encodeWrl(avatar);
  ASSERT_TRUE(text) << text.error().toString();
  const std::string& s = *text;
  EXPECT_EQ(s.rfind("#VRML V2.0 utf8\n", 0), 0u);
  for (const char* proto : {"PROTO Joint [", "PROTO Segment [", "PROTO Site [", "PROTO Humanoid ["}) {
    EXPECT_NE(s.find(proto), std::string::npos) << proto;
  }
  EXPECT_LT(s.find("PROTO Humanoid ["), s.find(" Humanoid {"));
  EXPECT_EQ(countOf(s, " Joint {\n"), std::size_t(hanim::kJointCount));
  EXPECT_EQ(countOf(s, " Segment {\n"), std::size_t(hanim::kJointCount));
  EXPECT_EQ(countOf(s, " Site { name"), avatar.structure->sites.size());
  EXPECT_NE(s.find("\"genericBodyVersion=" + std::to_string(body::kGenericBodyVersion) + "\""),
            std::string::npos);
  EXPECT_NE(s.find("\"gender=unknown\""), std::string::npos);
  EXPECT_NE(s.find("Viewpoint {"), std::string::npos);

  const DefUseScan scan = scanDefUse(s, std::regex(R"(DEF (\S+) )"), std::regex(R"(USE (\S+))"));
  EXPECT_TRUE(scan.useBeforeDef.empty()) << scan.useBeforeDef.front();
  EXPECT_EQ(std::set<std::string>(scan.defs.begin(), scan.defs.end()).size(), scan.defs.size())
      << "DEFs unique";
  for (const hanim::JointDef& j : hanim::joints()) {
    EXPECT_EQ(scan.uses.count("hanim_" + std::string(j.name)), 1u) << j.name << " in joints";
    EXPECT_EQ(scan.uses.count("hanim_" + std::string(j.segment)), 1u) << j.segment << " in segments";
  }
  // The root's centre is the avatar's, not the generic one.
  std::smatch centre;
  ASSERT_TRUE(std::regex_search(s, centre, std::regex(R"(name "HumanoidRoot"\s+center (\S+) (\S+) (\S+))")));
  EXPECT_NEAR(std::stod(centre[2]), avatar.jointCentres[0].y(), 1e-6);
  EXPECT_GT(std::abs(std::stod(centre[2]) - avatar.structure->jointCentres[0].y()), 1e-3);
}

TEST(ExportWrl, MotionRoutesEveryAnimatedJointFromOneClock) {
  const Result<std::string> text = encodeWrl(genericAvatar(&walk()));
  ASSERT_TRUE(text) << text.error().toString();
  const std::string& s = *text;
  EXPECT_EQ(countOf(s, " TimeSensor {"), 1u);
  const std::size_t interpolators = countOf(s, " OrientationInterpolator {");
  EXPECT_GE(interpolators, 10u);  // the walk moves hips, knees, ankles, shoulders, elbows, spine, head
  EXPECT_EQ(countOf(s, ".value_changed TO "), interpolators + countOf(s, " PositionInterpolator {"));
  const std::regex route(R"(ROUTE (\S+)\.value_changed TO (\S+)\.set_rotation)");
  std::set<std::string> targets;
  for (auto it = std::sregex_iterator(s.begin(), s.end(), route); it != std::sregex_iterator(); ++it) {
    targets.insert((*it)[2]);
  }
  EXPECT_EQ(targets.size(), interpolators);
  EXPECT_TRUE(targets.count("hanim_l_shoulder"));
  EXPECT_TRUE(targets.count("hanim_r_knee"));
  // A still joint gets no interpolator.
  EXPECT_FALSE(targets.count("hanim_l_pinky3"));
  // cycleInterval = clip duration.
  std::smatch cycle;
  ASSERT_TRUE(std::regex_search(s, cycle, std::regex(R"(cycleInterval (\S+))")));
  EXPECT_NEAR(std::stod(cycle[1]), walk().durationSeconds(), 1e-6);
}

TEST(ExportWrl, SkinReadBackEqualsBodyPositionsPerSegment) {
  const AvatarExport avatar = stretchedAvatar(nullptr);
  const Result<std::string> text = encodeWrl(avatar);
  ASSERT_TRUE(text) << text.error().toString();
  const Result<Mesh> read = readVrml(*text, "avatar.wrl");
  ASSERT_TRUE(read) << read.error().toString();
  EXPECT_EQ(read->triangleCount(), avatar.structure->skin.triangleCount());
  expectSamePointSet(avatar.positions, *read, 2e-6);
  // Per-segment parts duplicate the seam vertices: more vertices than the welded skin.
  EXPECT_GT(read->vertexCount(), avatar.positions.size());
}

// ---------------------------------------------------------------------------------------------- X3D

std::vector<double> numbersOf(const char* text) {
  std::vector<double> v;
  std::string s(text);
  for (char& c : s) {
    if (c == ',') c = ' ';
  }
  std::istringstream in(s);
  double x;
  while (in >> x)
    v.push_back(x);
  return v;
}

TEST(ExportX3d, SkinWeightsPerJointSumToVertexWeights) {
  const AvatarExport avatar = stretchedAvatar(&walk());
  const Result<std::string> text = encodeX3d(avatar);
  ASSERT_TRUE(text) << text.error().toString();
  pugi::xml_document doc;
  ASSERT_TRUE(doc.load_string(text->c_str()));
  const pugi::xml_node humanoid = doc.child("X3D").child("Scene").child("HAnimHumanoid");
  ASSERT_TRUE(humanoid);
  EXPECT_STREQ(humanoid.attribute("version").value(), "2.0");
  EXPECT_NE(std::string(humanoid.attribute("info").value()).find("genericBodyVersion="), std::string::npos);

  const std::size_t n = avatar.positions.size();
  std::vector<double> sum(n, 0.0);
  std::vector<std::map<int, double>> perVertex(n);
  int joints = 0;
  for (const pugi::xpath_node& x : doc.select_nodes("//HAnimJoint[@DEF]")) {
    const pugi::xml_node j = x.node();
    ++joints;
    const std::optional<int> index = hanim::jointIndex(j.attribute("name").value());
    ASSERT_TRUE(index) << j.attribute("name").value();
    const Vec3 centre(numbersOf(j.attribute("center").value()).data());
    EXPECT_LT((centre - avatar.jointCentres[*index]).norm(), 1e-6) << j.attribute("name").value();
    const std::vector<double> idx = numbersOf(j.attribute("skinCoordIndex").value());
    const std::vector<double> w = numbersOf(j.attribute("skinCoordWeight").value());
    ASSERT_EQ(idx.size(), w.size()) << j.attribute("name").value();
    for (std::size_t k = 0; k < idx.size(); ++k) {
      ASSERT_LT(idx[k], n);
      sum[static_cast<std::size_t>(idx[k])] += w[k];
      perVertex[static_cast<std::size_t>(idx[k])][*index] += w[k];
    }
  }
  EXPECT_EQ(joints, hanim::kJointCount);
  for (std::size_t v = 0; v < n; ++v) {
    ASSERT_NEAR(sum[v], 1.0, 1e-5) << "vertex " << v;
    const body::SkinWeights& bw = avatar.structure->weights[v];
    for (int k = 0; k < body::kMaxInfluences; ++k) {
      if (bw.joints[k] < 0) continue;
      ASSERT_NEAR(perVertex[v][bw.joints[k]], bw.weights[k], 1e-6) << "vertex " << v;
    }
  }
}

TEST(ExportX3d, SkinCoordUsedAndEveryJointListedDefBeforeUse) {
  const Result<std::string> text = encodeX3d(genericAvatar(&walk()));
  ASSERT_TRUE(text) << text.error().toString();
  const DefUseScan scan = scanDefUse(*text, std::regex(R"(DEF='([^']+)')"), std::regex(R"(USE='([^']+)')"));
  EXPECT_TRUE(scan.useBeforeDef.empty()) << scan.useBeforeDef.front();
  EXPECT_EQ(std::set<std::string>(scan.defs.begin(), scan.defs.end()).size(), scan.defs.size())
      << "DEFs unique";
  pugi::xml_document doc;
  ASSERT_TRUE(doc.load_string(text->c_str()));
  const pugi::xml_node humanoid = doc.child("X3D").child("Scene").child("HAnimHumanoid");
  std::set<std::string> listed;
  for (pugi::xml_node c : humanoid.children("HAnimJoint")) {
    if (std::string(c.attribute("containerField").value()) == "joints")
      listed.insert(c.attribute("USE").value());
  }
  for (const hanim::JointDef& j : hanim::joints())
    EXPECT_TRUE(listed.count("hanim_" + std::string(j.alias))) << j.alias;
  const pugi::xml_node coord = humanoid.find_child_by_attribute("Coordinate", "containerField", "skinCoord");
  ASSERT_TRUE(coord);
  const pugi::xml_node skin = humanoid.find_child_by_attribute("Shape", "containerField", "skin");
  ASSERT_TRUE(skin);
  EXPECT_EQ(std::string(skin.child("IndexedFaceSet").child("Coordinate").attribute("USE").value()),
            coord.attribute("DEF").value());
  EXPECT_FALSE(humanoid.find_child_by_attribute("Normal", "containerField", "skinNormal"));
  // With skinNormals the Normal is DEF'd beside skinCoord and USEd by the skin geometry.
  SceneExportOptions withNormals;
  withNormals.skinNormals = true;
  const std::string normals = *encodeX3d(genericAvatar(), withNormals);
  const DefUseScan normalScan =
      scanDefUse(normals, std::regex(R"(DEF='([^']+)')"), std::regex(R"(USE='([^']+)')"));
  EXPECT_TRUE(normalScan.useBeforeDef.empty());
  EXPECT_EQ(normalScan.uses.count("hanim_skinNormal"), 1u);
  EXPECT_EQ(countOf(normals, "containerField='skinNormal' vector='"), 1u);
  EXPECT_EQ(humanoid.select_nodes(".//HAnimSite[@DEF]").size(), genericAvatar().structure->sites.size());
  EXPECT_EQ(humanoid.select_nodes("HAnimSite[@containerField='sites']").size(),
            genericAvatar().structure->sites.size());
  // Every ROUTE names DEF'd nodes, and rotation routes go to joints.
  std::set<std::string> defs(scan.defs.begin(), scan.defs.end());
  std::size_t rotationRoutes = 0;
  for (pugi::xml_node r : doc.child("X3D").child("Scene").children("ROUTE")) {
    EXPECT_TRUE(defs.count(r.attribute("fromNode").value()));
    EXPECT_TRUE(defs.count(r.attribute("toNode").value()));
    if (std::string(r.attribute("toField").value()) == "set_rotation") ++rotationRoutes;
  }
  EXPECT_EQ(rotationRoutes, doc.select_nodes("//OrientationInterpolator").size());
}

TEST(ExportX3d, InterpolatorKeysReproduceTheMotion) {
  const Result<std::string> text = encodeX3d(genericAvatar(&walk()));
  ASSERT_TRUE(text) << text.error().toString();
  pugi::xml_document doc;
  ASSERT_TRUE(doc.load_string(text->c_str()));
  const pugi::xml_node interp = doc.find_node([](pugi::xml_node n) {
    return std::string(n.name()) == "OrientationInterpolator" &&
           std::string(n.attribute("DEF").value()) == "hanim_l_hip_rotator";
  });
  ASSERT_TRUE(interp);
  const std::vector<double> keys = numbersOf(interp.attribute("key").value());
  const std::vector<double> values = numbersOf(interp.attribute("keyValue").value());
  ASSERT_EQ(keys.size(), walk().frameCount);
  ASSERT_EQ(values.size(), 4 * keys.size());
  const auto hipIt = std::find(walk().joints.begin(), walk().joints.end(), "l_hip");
  ASSERT_NE(hipIt, walk().joints.end());
  const std::size_t hip = static_cast<std::size_t>(hipIt - walk().joints.begin());
  for (std::size_t k = 0; k < keys.size(); k += 7) {
    const Eigen::Quaterniond q(Eigen::AngleAxisd(
        values[4 * k + 3], Vec3(values[4 * k], values[4 * k + 1], values[4 * k + 2]).normalized()));
    EXPECT_NEAR(q.angularDistance(walk().frame(k)[hip]), 0.0, 1e-5) << "frame " << k;
  }
  EXPECT_NEAR(keys.front(), 0.0, 0.0);
  EXPECT_NEAR(keys.back(), 1.0, 0.0);
}

TEST(ExportX3d, SkinReadBackEqualsBodyPositions) {
  const AvatarExport avatar = stretchedAvatar(nullptr);
  const Result<std::string> text = encodeX3d(avatar);
  ASSERT_TRUE(text) << text.error().toString();
  const Result<Mesh> read = readX3d(*text, "avatar.x3d");
  ASSERT_TRUE(read) << read.error().toString();
  ASSERT_EQ(read->vertexCount(), avatar.positions.size());
  ASSERT_EQ(read->triangleCount(), avatar.structure->skin.triangleCount());
  double worst = 0;
  for (std::size_t v = 0; v < avatar.positions.size(); ++v) {
    worst = std::max(worst, (read->positions[v] - avatar.positions[v]).norm());
  }
  EXPECT_LT(worst, 2e-6);
  EXPECT_EQ(read->triangles, avatar.structure->skin.triangles);
}

// ---------------------------------------------------------------------------------------------- glTF

struct Glb {
  json gltf;
  std::string bin;
};

std::uint32_t u32(const std::string& s, std::size_t at) {
  std::uint32_t v;
  std::memcpy(&v, s.data() + at, 4);
  return v;
}

Glb parseGlb(const std::string& bytes) {
  Glb g;
  EXPECT_GE(bytes.size(), 28u);
  EXPECT_EQ(u32(bytes, 0), 0x46546C67u);
  EXPECT_EQ(u32(bytes, 4), 2u);
  EXPECT_EQ(u32(bytes, 8), bytes.size());
  const std::uint32_t jsonLength = u32(bytes, 12);
  EXPECT_EQ(u32(bytes, 16), 0x4E4F534Au);
  EXPECT_EQ(jsonLength % 4, 0u);
  g.gltf = json::parse(bytes.substr(20, jsonLength));
  const std::size_t binAt = 20 + jsonLength;
  const std::uint32_t binLength = u32(bytes, binAt);
  EXPECT_EQ(u32(bytes, binAt + 4), 0x004E4942u);
  EXPECT_EQ(binLength % 4, 0u);
  EXPECT_EQ(binAt + 8 + binLength, bytes.size());
  g.bin = bytes.substr(binAt + 8, binLength);
  return g;
}

template <class T>
std::vector<T> accessorData(const Glb& g, int accessor, int components) {
  const json& a = g.gltf["accessors"][accessor];
  const json& v = g.gltf["bufferViews"][a["bufferView"].get<int>()];
  const std::size_t count = a["count"].get<std::size_t>() * components;
  std::vector<T> out(count);
  const std::size_t offset = v["byteOffset"].get<std::size_t>() + a.value("byteOffset", std::size_t(0));
  EXPECT_LE(offset + count * sizeof(T), g.bin.size());
  EXPECT_EQ(offset % sizeof(T), 0u);
  std::memcpy(out.data(), g.bin.data() + offset, count * sizeof(T));
  return out;
}

Eigen::Matrix4d nodeLocal(const json& node, const std::optional<Eigen::Quaterniond>& rotation = std::nullopt,
                          const std::optional<Vec3>& translation = std::nullopt) {
  Eigen::Affine3d m = Eigen::Affine3d::Identity();
  Vec3 t(0, 0, 0);
  if (node.contains("translation"))
    t = Vec3(node["translation"][0], node["translation"][1], node["translation"][2]);
  if (translation) t = *translation;
  m.translate(t);
  if (rotation) m.rotate(*rotation);
  return m.matrix();
}

TEST(ExportGlb, ChunksAccessorsSkinAndAnimation) {
  const AvatarExport avatar = stretchedAvatar(&walk());
  const Result<std::string> bytes = encodeGlb(avatar);
  ASSERT_TRUE(bytes) << bytes.error().toString();
  const Glb g = parseGlb(*bytes);
  const json& gltf = g.gltf;
  EXPECT_EQ(gltf["asset"]["version"], "2.0");
  EXPECT_EQ(gltf["asset"]["extras"]["genericBodyVersion"], body::kGenericBodyVersion);
  EXPECT_EQ(gltf["buffers"][0]["byteLength"].get<std::size_t>(), g.bin.size());
  for (const json& v : gltf["bufferViews"])
    EXPECT_EQ(v["byteOffset"].get<std::size_t>() % 4, 0u);

  const json& prim = gltf["meshes"][0]["primitives"][0];
  const std::size_t n = avatar.positions.size();
  for (const char* attr : {"POSITION", "NORMAL", "JOINTS_0", "WEIGHTS_0"}) {
    EXPECT_EQ(gltf["accessors"][prim["attributes"][attr].get<int>()]["count"].get<std::size_t>(), n) << attr;
  }
  EXPECT_FALSE(prim["attributes"].contains("TEXCOORD_0"));  // no texture: no UVs and no seam copies
  EXPECT_EQ(gltf["accessors"][prim["indices"].get<int>()]["count"].get<std::size_t>(),
            3 * avatar.structure->skin.triangleCount());
  const std::vector<float> pos = accessorData<float>(g, prim["attributes"]["POSITION"], 3);
  for (std::size_t v = 0; v < n; v += 97) {
    EXPECT_NEAR(pos[3 * v + 1], avatar.positions[v].y(), 1e-6) << v;
  }
  // Unused influence slots are joint 0 with weight 0; weights sum to 1.
  const std::vector<std::uint8_t> joints = accessorData<std::uint8_t>(g, prim["attributes"]["JOINTS_0"], 4);
  const std::vector<float> weights = accessorData<float>(g, prim["attributes"]["WEIGHTS_0"], 4);
  for (std::size_t v = 0; v < n; ++v) {
    float sum = 0;
    for (int k = 0; k < 4; ++k) {
      sum += weights[4 * v + k];
      if (weights[4 * v + k] == 0) {
        ASSERT_EQ(joints[4 * v + k], 0) << v;
      }
      ASSERT_LT(joints[4 * v + k], hanim::kJointCount);
    }
    ASSERT_NEAR(sum, 1.0f, 1e-6f) << v;
  }

  // Joint nodes named after H-Anim, hierarchical, and IBM * global bind transform = identity.
  const json& skin = gltf["skins"][0];
  ASSERT_EQ(skin["joints"].size(), std::size_t(hanim::kJointCount));
  const std::vector<float> ibm = accessorData<float>(g, skin["inverseBindMatrices"], 16);
  std::vector<Eigen::Matrix4d> global(gltf["nodes"].size(), Eigen::Matrix4d::Identity());
  std::vector<int> parentNode(gltf["nodes"].size(), -1);
  for (std::size_t i = 0; i < gltf["nodes"].size(); ++i) {
    for (const json& c : gltf["nodes"][i].value("children", json::array()))
      parentNode[c.get<int>()] = static_cast<int>(i);
  }
  for (int j = 0; j < hanim::kJointCount; ++j) {
    const int node = skin["joints"][j];
    EXPECT_EQ(gltf["nodes"][node]["name"], std::string(hanim::joints()[j].alias));
    const int parent = parentNode[node];
    global[node] =
        (parent >= 0 ? global[parent] : Eigen::Matrix4d::Identity()) * nodeLocal(gltf["nodes"][node]);
    const Eigen::Matrix4d inv = Eigen::Map<const Eigen::Matrix4f>(ibm.data() + 16 * j).cast<double>();
    EXPECT_TRUE((inv * global[node]).isIdentity(1e-6)) << hanim::joints()[j].name;
    if (j > 0) {
      EXPECT_EQ(parent, 1 + hanim::joints()[j].parent) << hanim::joints()[j].name;
    }
  }

  // One rotation channel per animated joint; at every sampled frame the glTF joint globals times IBM
  // reproduce the station's own skinning transforms.
  const json& anim = gltf["animations"][0];
  std::map<int, std::vector<float>> rotations;
  std::vector<float> times;
  for (const json& ch : anim["channels"]) {
    const json& sampler = anim["samplers"][ch["sampler"].get<int>()];
    EXPECT_EQ(sampler["interpolation"], "LINEAR");
    times = accessorData<float>(g, sampler["input"], 1);
    if (ch["target"]["path"] == "rotation") {
      rotations[ch["target"]["node"].get<int>()] = accessorData<float>(g, sampler["output"], 4);
    }
  }
  EXPECT_EQ(times.size(), walk().frameCount);
  EXPECT_GE(rotations.size(), 10u);
  const animation::Skeleton skeleton = animation::hanimSkeletonWithCentres(avatar.jointCentres);
  for (std::size_t k : {std::size_t(0), walk().frameCount / 3, walk().frameCount - 1}) {
    const animation::Pose pose =
        animation::poseForSkeleton(walk(), animation::samplePose(walk(), times[k]), skeleton);
    const std::vector<Eigen::Isometry3d> world = *animation::evaluatePose(skeleton, pose);
    const std::vector<Eigen::Isometry3d> expected = animation::skinningTransforms(world, avatar.jointCentres);
    std::vector<Eigen::Matrix4d> posed(gltf["nodes"].size(), Eigen::Matrix4d::Identity());
    for (int j = 0; j < hanim::kJointCount; ++j) {
      const int node = 1 + j;
      std::optional<Eigen::Quaterniond> q;
      if (rotations.count(node)) {
        const float* r = rotations[node].data() + 4 * k;
        q = Eigen::Quaterniond(r[3], r[0], r[1], r[2]);
      }
      const int parent = parentNode[node];
      posed[node] =
          (parent >= 1 ? posed[parent] : Eigen::Matrix4d::Identity()) * nodeLocal(gltf["nodes"][node], q);
      const Eigen::Matrix4d inv = Eigen::Map<const Eigen::Matrix4f>(ibm.data() + 16 * j).cast<double>();
      EXPECT_TRUE((posed[node] * inv).isApprox(expected[j].matrix(), 1e-5))
          << hanim::joints()[j].name << " frame " << k;
    }
  }
}

// A named pose (the capture pose) is the .glb's second animation: a held pose whose keys are its rotations.
TEST(ExportGlb, NamedPoseIsASecondAnimation) {
  animation::Motion pose;
  pose.name = "capture_pose";
  pose.joints = animation::hanimSkeleton().names;
  pose.frameCount = 1;
  pose.rotations.assign(pose.joints.size(), Eigen::Quaterniond::Identity());
  const std::size_t elbow = *animation::hanimSkeleton().find("l_elbow");
  const Eigen::Quaterniond bent(Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitX()));
  pose.rotations[elbow] = bent;
  pose.rootTranslation = {Eigen::Vector3d(0.1, 0, -0.2)};
  AvatarExport avatar = stretchedAvatar(&walk());
  avatar.pose = &pose;
  const Result<std::string> bytes = encodeGlb(avatar);
  ASSERT_TRUE(bytes) << bytes.error().toString();
  const Glb g = parseGlb(*bytes);
  const json& animations = g.gltf["animations"];
  ASSERT_EQ(animations.size(), 2u);
  EXPECT_EQ(animations[0]["name"], walk().name);
  const json& held = animations[1];
  EXPECT_EQ(held["name"], "capture_pose");
  bool sawElbow = false, sawRoot = false;
  for (const json& ch : held["channels"]) {
    const json& sampler = held["samplers"][ch["sampler"].get<int>()];
    const int node = ch["target"]["node"].get<int>();
    if (ch["target"]["path"] == "rotation" && node == 1 + static_cast<int>(elbow)) {
      const std::vector<float> q = accessorData<float>(g, sampler["output"], 4);
      ASSERT_EQ(q.size(), 8u);  // two identical keys
      EXPECT_NEAR(q[0], bent.x(), 1e-6);
      EXPECT_NEAR(q[3], bent.w(), 1e-6);
      sawElbow = true;
    }
    if (ch["target"]["path"] == "translation") {
      const std::vector<float> t = accessorData<float>(g, sampler["output"], 3);
      EXPECT_NEAR(t[2], avatar.jointCentres[0].z() - 0.2, 1e-6);
      sawRoot = true;
    }
  }
  EXPECT_TRUE(sawElbow);
  EXPECT_TRUE(sawRoot);
  // A pose has one frame.
  AvatarExport twoFrames = stretchedAvatar(&walk());
  twoFrames.pose = &walk();
  const Result<std::string> bad = encodeGlb(twoFrames);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message().find("exactly one"), std::string::npos) << bad.error().message();
}

TEST(ExportGlb, TextureDuplicatesSeamVerticesDeterministically) {
  AvatarExport avatar = genericAvatar(&walk());
  Image<std::uint8_t> atlas(64, 64, 3, 128);
  for (int y = 0; y < 64; ++y)
    atlas.at(y, y, 0) = 255;
  avatar.texture = &atlas;
  for (std::size_t v = 0; v < avatar.structure->skin.vertexCount(); ++v) {
    avatar.vertexColours.push_back(Rgb8(static_cast<std::uint8_t>(v % 256), 100, 200));
  }
  const Result<std::string> a = encodeGlb(avatar);
  const Result<std::string> b = encodeGlb(avatar);
  ASSERT_TRUE(a) << a.error().toString();
  ASSERT_TRUE(b);
  EXPECT_EQ(*a, *b);
  const Glb g = parseGlb(*a);
  const json& prim = g.gltf["meshes"][0]["primitives"][0];
  ASSERT_TRUE(prim["attributes"].contains("TEXCOORD_0"));
  ASSERT_TRUE(prim["attributes"].contains("COLOR_0"));
  ASSERT_EQ(g.gltf["images"].size(), 1u);
  EXPECT_EQ(g.gltf["images"][0]["mimeType"], "image/png");
  const std::size_t count = g.gltf["accessors"][prim["attributes"]["POSITION"].get<int>()]["count"];
  EXPECT_GT(count, avatar.structure->skin.vertexCount());  // the atlas has seams
  // Every corner's UV in the glb is the body's corner UV (v flipped).
  const std::vector<float> uv = accessorData<float>(g, prim["attributes"]["TEXCOORD_0"], 2);
  const std::vector<std::uint16_t> idx = accessorData<std::uint16_t>(g, prim["indices"], 1);
  const std::vector<float> pos = accessorData<float>(g, prim["attributes"]["POSITION"], 3);
  for (std::size_t c = 0; c < idx.size(); ++c) {
    const Vec2f& want = avatar.structure->cornerUvs[c];
    ASSERT_NEAR(uv[2 * idx[c]], want.x(), 1e-7) << c;
    ASSERT_NEAR(uv[2 * idx[c] + 1], 1.0f - want.y(), 1e-7) << c;
    const Vec3& p = avatar.structure->skin.positions[avatar.structure->skin.triangles[c / 3][c % 3]];
    ASSERT_NEAR(pos[3 * idx[c]], p.x(), 1e-6);
  }
}

// ---------------------------------------------------------------------------------------------- scenes with
// texture

TEST(ExportScenes, TextureWrittenBesideSceneFiles) {
  AvatarExport avatar = genericAvatar();
  Image<std::uint8_t> atlas(16, 16, 3, 90);
  avatar.texture = &atlas;
  const std::filesystem::path dir = testing::makeTempDir("export-tex");
  ASSERT_TRUE(writeX3d(dir / "a.x3d", avatar));
  ASSERT_TRUE(writeWrl(dir / "b.wrl", avatar));
  EXPECT_TRUE(std::filesystem::exists(dir / "a.png"));
  EXPECT_TRUE(std::filesystem::exists(dir / "b.png"));
  const std::string x3d = *readFile(dir / "a.x3d");
  EXPECT_NE(x3d.find("<ImageTexture url='\"a.png\"'/>"), std::string::npos);
  EXPECT_NE(x3d.find("texCoordIndex='0 1 2 -1 3 4 5 -1"), std::string::npos);
  EXPECT_NE(readFile(dir / "b.wrl")->find("ImageTexture { url \"b.png\" }"), std::string::npos);
}

// ---------------------------------------------------------------------------------------------- posed meshes

TEST(ExportPosed, DefaultPoseIsTheSkinAndMotionMovesIt) {
  const AvatarExport avatar = stretchedAvatar(&walk());
  const Result<Mesh> rest = posedMesh(avatar, animation::identityPose(animation::hanimSkeleton()));
  ASSERT_TRUE(rest) << rest.error().toString();
  ASSERT_EQ(rest->positions.size(), avatar.positions.size());
  for (std::size_t v = 0; v < avatar.positions.size(); ++v)
    ASSERT_LT((rest->positions[v] - avatar.positions[v]).norm(), 1e-12);
  const Result<Mesh> moved = posedMeshAt(avatar, 0.3);
  ASSERT_TRUE(moved) << moved.error().toString();
  double largest = 0;
  for (std::size_t v = 0; v < avatar.positions.size(); ++v) {
    largest = std::max(largest, (moved->positions[v] - avatar.positions[v]).norm());
  }
  EXPECT_GT(largest, 0.05);  // a knee lifted by a walk step moves the foot by decimetres
  EXPECT_EQ(moved->triangles, avatar.structure->skin.triangles);

  const std::filesystem::path dir = testing::makeTempDir("export-posed");
  ASSERT_TRUE(writePosedMeshAt(dir / "p.ply", avatar, 0.3));
  ASSERT_TRUE(writePosedMeshAt(dir / "p.obj", avatar, 0.3));
  const std::string ply = *readFile(dir / "p.ply");
  EXPECT_NE(
      ply.substr(0, 200).find("comment generic body version " + std::to_string(body::kGenericBodyVersion)),
      std::string::npos);
  const Result<Mesh> back = readMesh(dir / "p.ply");
  ASSERT_TRUE(back) << back.error().toString();
  ASSERT_EQ(back->vertexCount(), moved->vertexCount());
  for (std::size_t v = 0; v < back->vertexCount(); v += 53)
    EXPECT_LT((back->positions[v] - moved->positions[v]).norm(), 1e-5);
  EXPECT_EQ(readFile(dir / "p.obj")->rfind("# generic body version", 0), 0u);
  EXPECT_FALSE(writePosedMeshAt(dir / "p.stl", avatar, 0.3));
}

// ---------------------------------------------------------------------------------------------- errors

TEST(ExportErrors, BadInputsAreReportedNotWritten) {
  AvatarExport avatar = genericAvatar();
  avatar.positions.assign(10, Vec3::Zero());
  Result<std::string> r = encodeX3d(avatar);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code(), ErrorCode::kInvalidArgument);
  EXPECT_NE(r.error().message().find("10 positions"), std::string::npos);

  AvatarExport none;
  EXPECT_FALSE(encodeGlb(none));
  AvatarExport badName = genericAvatar();
  badName.name = "bad name'";
  EXPECT_FALSE(encodeWrl(badName));
  AvatarExport badInfo = genericAvatar();
  badInfo.info.push_back({"a=b", "c"});
  EXPECT_FALSE(encodeX3d(badInfo));
  animation::Motion broken = walk();
  broken.rotations.pop_back();
  EXPECT_FALSE(encodeGlb(genericAvatar(&broken)));
  const std::filesystem::path dir = testing::makeTempDir("export-err");
  EXPECT_FALSE(writeGlb(dir / "x.glb", none));
  EXPECT_FALSE(std::filesystem::exists(dir / "x.glb"));
}

TEST(ExportScenes, StillMotionWritesNoInterpolatorsAndInfoIsEscaped) {
  const animation::Motion still = animation::identityMotion(animation::hanimSkeleton(), 5, 30, "still");
  AvatarExport avatar = genericAvatar(&still);
  avatar.info.push_back({"authorName", "O'Neil & \"Co\""});
  const std::string x3d = *encodeX3d(avatar);
  EXPECT_EQ(x3d.find("TimeSensor"), std::string::npos);
  pugi::xml_document doc;
  ASSERT_TRUE(doc.load_string(x3d.c_str()));
  const std::string info = doc.child("X3D").child("Scene").child("HAnimHumanoid").attribute("info").value();
  EXPECT_NE(info.find("\"authorName=O'Neil & \\\"Co\\\"\""), std::string::npos) << info;
  const std::string wrl = *encodeWrl(avatar);
  EXPECT_EQ(wrl.find("TimeSensor"), std::string::npos);
  EXPECT_NE(wrl.find("\"authorName=O'Neil & \\\"Co\\\"\""), std::string::npos);
}

}  // namespace
}  // namespace station::exporter
