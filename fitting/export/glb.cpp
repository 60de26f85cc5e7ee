#include <nlohmann/json.hpp>

#include <cstring>
#include <limits>
#include <map>

#include "core/fs.h"
#include "core/log.h"
#include "fitting/export/export_internal.h"
#include "fitting/export/texture_file.h"
#include "fitting/hanim/hanim.h"

namespace station::exporter {
namespace {

using nlohmann::json;

// glTF constants (glTF 2.0 §3.6 and §5).
constexpr int kFloat = 5126;
constexpr int kUnsignedByte = 5121;
constexpr int kUnsignedShort = 5123;
constexpr int kUnsignedInt = 5125;
constexpr int kArrayBuffer = 34962;
constexpr int kElementArrayBuffer = 34963;
constexpr std::uint32_t kGlbMagic = 0x46546C67;   // "glTF"
constexpr std::uint32_t kChunkJson = 0x4E4F534A;  // "JSON"
constexpr std::uint32_t kChunkBin = 0x004E4942;   // "BIN\0"

// The binary buffer and its views/accessors, built together so offsets stay 4-byte aligned.
class BufferBuilder {
 public:
  template <class T>
  int addView(const std::vector<T>& values, int target) {
    while (bin_.size() % 4)
      bin_.push_back('\0');
    const std::size_t offset = bin_.size();
    const std::size_t bytes = values.size() * sizeof(T);
    bin_.resize(offset + bytes);
    if (bytes) std::memcpy(bin_.data() + offset, values.data(), bytes);
    json view = {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", bytes}};
    if (target) view["target"] = target;
    views_.push_back(view);
    return static_cast<int>(views_.size()) - 1;
  }
  int addBytes(const std::string& bytes) {
    while (bin_.size() % 4)
      bin_.push_back('\0');
    const std::size_t offset = bin_.size();
    bin_ += bytes;
    views_.push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", bytes.size()}});
    return static_cast<int>(views_.size()) - 1;
  }
  int addAccessor(json accessor) {
    accessors_.push_back(std::move(accessor));
    return static_cast<int>(accessors_.size()) - 1;
  }
  // A float accessor of `width` components per element with min/max (required for POSITION and
  // animation inputs, harmless elsewhere).
  int floats(const std::vector<float>& values, int width, const char* type, int target, bool bounds) {
    const int view = addView(values, target);
    json a = {
        {"bufferView", view}, {"componentType", kFloat}, {"count", values.size() / width}, {"type", type}};
    if (bounds && !values.empty()) {
      std::vector<float> lo(width, std::numeric_limits<float>::max()),
          hi(width, -std::numeric_limits<float>::max());
      for (std::size_t i = 0; i < values.size(); ++i) {
        lo[i % width] = std::min(lo[i % width], values[i]);
        hi[i % width] = std::max(hi[i % width], values[i]);
      }
      a["min"] = lo;
      a["max"] = hi;
    }
    return addAccessor(a);
  }
  std::string& bin() { return bin_; }
  json views() const { return views_; }
  json accessors() const { return accessors_; }

 private:
  std::string bin_;
  json views_ = json::array();
  json accessors_ = json::array();
};

void appendU32(std::string& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i)
    out += static_cast<char>((v >> (8 * i)) & 0xFF);
}

// glTF vertices: the skin's vertices in their order, then (with a texture) one copy per extra UV that a
// corner needs at an atlas seam, in triangle-corner order, so the mapping is deterministic.
struct GltfVertices {
  std::vector<std::uint32_t> source;   // glTF vertex -> skin vertex
  std::vector<Vec2f> uvs;              // per glTF vertex (empty without texture)
  std::vector<std::uint32_t> indices;  // 3 per triangle, glTF vertex indices
};

GltfVertices splitAtSeams(const detail::Model& m) {
  const body::GenericBody& b = *m.body;
  GltfVertices g;
  const std::size_t n = m.vertexCount();
  g.source.resize(n);
  for (std::uint32_t v = 0; v < n; ++v)
    g.source[v] = v;
  g.indices.reserve(3 * b.skin.triangleCount());
  if (!m.texture) {
    for (const Tri& t : b.skin.triangles)
      g.indices.insert(g.indices.end(), {t[0], t[1], t[2]});
    return g;
  }
  g.uvs = b.skin.uvs;
  std::map<std::pair<std::uint32_t, std::pair<float, float>>, std::uint32_t> copies;
  for (std::size_t t = 0; t < b.skin.triangleCount(); ++t) {
    for (int c = 0; c < 3; ++c) {
      const std::uint32_t v = b.skin.triangles[t][c];
      const Vec2f& uv = b.cornerUvs[3 * t + c];
      if (uv == b.skin.uvs[v]) {
        g.indices.push_back(v);
        continue;
      }
      const auto key = std::make_pair(v, std::make_pair(uv.x(), uv.y()));
      auto [it, inserted] = copies.emplace(key, static_cast<std::uint32_t>(g.source.size()));
      if (inserted) {
        g.source.push_back(v);
        g.uvs.push_back(uv);
      }
      g.indices.push_back(it->second);
    }
  }
  return g;
}

Result<std::string> buildGlb(const detail::Model& m, const GlbExportOptions& options) {
  const body::GenericBody& b = *m.body;
  const GltfVertices g = splitAtSeams(m);
  const std::size_t count = g.source.size();
  BufferBuilder buf;

  std::vector<float> positions, normals;
  positions.reserve(3 * count);
  normals.reserve(3 * count);
  for (std::uint32_t s : g.source) {
    for (int i = 0; i < 3; ++i)
      positions.push_back(static_cast<float>(m.positions[s][i]));
    for (int i = 0; i < 3; ++i)
      normals.push_back(m.normals[s][i]);
  }
  json attributes;
  attributes["POSITION"] = buf.floats(positions, 3, "VEC3", kArrayBuffer, true);
  attributes["NORMAL"] = buf.floats(normals, 3, "VEC3", kArrayBuffer, false);
  if (m.texture) {
    std::vector<float> uv;
    // glTF's v axis points down the image; the atlas's points up.
    for (const Vec2f& t : g.uvs)
      uv.insert(uv.end(), {t.x(), 1.0f - t.y()});
    attributes["TEXCOORD_0"] = buf.floats(uv, 2, "VEC2", kArrayBuffer, false);
  }
  if (!m.colours.empty()) {
    std::vector<std::uint8_t> rgba;
    for (std::uint32_t s : g.source)
      rgba.insert(rgba.end(), {m.colours[s][0], m.colours[s][1], m.colours[s][2], 255});
    const int view = buf.addView(rgba, kArrayBuffer);
    attributes["COLOR_0"] = buf.addAccessor({{"bufferView", view},
                                             {"componentType", kUnsignedByte},
                                             {"normalized", true},
                                             {"count", count},
                                             {"type", "VEC4"}});
  }
  {
    // Unused influence slots are joint 0 with weight 0 (a non-zero joint with weight 0 is a validator
    // warning).
    std::vector<std::uint8_t> joints;
    std::vector<float> weights;
    for (std::uint32_t s : g.source) {
      const body::SkinWeights& w = b.weights[s];
      double sum = 0;
      for (int k = 0; k < body::kMaxInfluences; ++k) {
        if (w.joints[k] >= 0 && w.weights[k] > 0) sum += w.weights[k];
      }
      if (!(sum > 0)) {
        return Error(ErrorCode::kInvalidArgument,
                     "export: skin vertex " + std::to_string(s) + " has no joint weight");
      }
      for (int k = 0; k < body::kMaxInfluences; ++k) {
        const bool used = w.joints[k] >= 0 && w.weights[k] > 0;
        joints.push_back(used ? static_cast<std::uint8_t>(w.joints[k]) : 0);
        weights.push_back(used ? static_cast<float>(w.weights[k] / sum) : 0.0f);
      }
    }
    const int jv = buf.addView(joints, kArrayBuffer);
    attributes["JOINTS_0"] = buf.addAccessor(
        {{"bufferView", jv}, {"componentType", kUnsignedByte}, {"count", count}, {"type", "VEC4"}});
    attributes["WEIGHTS_0"] = buf.floats(weights, 4, "VEC4", kArrayBuffer, false);
  }
  int indices = 0;
  if (count <= std::numeric_limits<std::uint16_t>::max()) {
    std::vector<std::uint16_t> i16(g.indices.begin(), g.indices.end());
    const int view = buf.addView(i16, kElementArrayBuffer);
    indices = buf.addAccessor(
        {{"bufferView", view}, {"componentType", kUnsignedShort}, {"count", i16.size()}, {"type", "SCALAR"}});
  } else {
    const int view = buf.addView(g.indices, kElementArrayBuffer);
    indices = buf.addAccessor({{"bufferView", view},
                               {"componentType", kUnsignedInt},
                               {"count", g.indices.size()},
                               {"type", "SCALAR"}});
  }

  // Nodes: 0 = the skinned mesh (scene root, no transform), 1 + j = joint j, hierarchical, local translation
  // = centre - parent centre, so the bind pose is every joint at identity rotation.
  json nodes = json::array();
  nodes.push_back({{"name", m.name}, {"mesh", 0}, {"skin", 0}});
  std::vector<float> inverseBind;
  json skinJoints = json::array();
  for (int j = 0; j < hanim::kJointCount; ++j) {
    const hanim::JointDef& d = hanim::joints()[j];
    const int parent = d.parent;
    const Vec3 local = parent < 0 ? m.centres[j] : Vec3(m.centres[j] - m.centres[parent]);
    json node = {{"name", std::string(options.hanim2Names ? d.alias : d.name)},
                 {"translation", {local.x(), local.y(), local.z()}}};
    json children = json::array();
    for (int c : hanim::children(j))
      children.push_back(1 + c);
    if (!children.empty()) node["children"] = children;
    node["extras"] = {{"hanim1Name", std::string(d.name)}, {"hanim2Name", std::string(d.alias)}};
    nodes.push_back(node);
    skinJoints.push_back(1 + j);
    // Inverse of the bind transform Translation(centre): column-major 4x4.
    const Vec3& c = m.centres[j];
    const float ibm[16] = {1,
                           0,
                           0,
                           0,
                           0,
                           1,
                           0,
                           0,
                           0,
                           0,
                           1,
                           0,
                           static_cast<float>(-c.x()),
                           static_cast<float>(-c.y()),
                           static_cast<float>(-c.z()),
                           1};
    inverseBind.insert(inverseBind.end(), ibm, ibm + 16);
  }
  json gltf;
  gltf["asset"] = {{"version", "2.0"},
                   {"generator", "booth station exporter"},
                   {"extras", {{"genericBodyVersion", b.version}, {"info", m.info}}}};
  gltf["scene"] = 0;
  gltf["scenes"] = {{{"name", m.name}, {"nodes", {0, 1}}}};
  gltf["nodes"] = nodes;
  gltf["skins"] = {{{"name", m.name + "_skeleton"},
                    {"joints", skinJoints},
                    {"skeleton", 1},
                    {"inverseBindMatrices", buf.floats(inverseBind, 16, "MAT4", 0, false)}}};

  json material = {{"name", "skin"}, {"doubleSided", false}};
  json pbr = {{"metallicFactor", 0.0}, {"roughnessFactor", 0.8}};
  if (m.texture) {
    STATION_ASSIGN_OR_RETURN(const std::string png, detail::encodePngBytes(*m.texture));
    const int view = buf.addBytes(png);
    gltf["images"] = {{{"bufferView", view}, {"mimeType", "image/png"}, {"name", "atlas"}}};
    gltf["samplers"] = {{{"magFilter", 9729}, {"minFilter", 9987}, {"wrapS", 33071}, {"wrapT", 33071}}};
    gltf["textures"] = {{{"source", 0}, {"sampler", 0}}};
    pbr["baseColorTexture"] = {{"index", 0}};
  } else if (m.colours.empty()) {
    pbr["baseColorFactor"] = {0.8, 0.62, 0.5, 1.0};
  }
  material["pbrMetallicRoughness"] = pbr;
  gltf["materials"] = {material};
  gltf["meshes"] = {
      {{"name", m.name + "_skin"},
       {"primitives", {{{"attributes", attributes}, {"indices", indices}, {"material", 0}, {"mode", 4}}}},
       {"extras", {{"genericBodyVersion", b.version}}}}};

  // One glTF animation per clip: the motion first (what viewers play), then the named pose.
  json animations = json::array();
  for (const std::optional<detail::Clip>* source : {&m.clip, &m.pose}) {
    if (!*source) continue;
    const detail::Clip& clip = **source;
    std::vector<float> times;
    for (std::size_t k = 0; k < clip.frames; ++k)
      times.push_back(static_cast<float>(clip.time(k)));
    const int input = buf.floats(times, 1, "SCALAR", 0, true);
    json samplers = json::array(), channels = json::array();
    for (const detail::RotationChannel& ch : clip.channels) {
      std::vector<float> q;
      for (const Eigen::Quaterniond& r : ch.rotations) {
        q.insert(q.end(), {static_cast<float>(r.x()), static_cast<float>(r.y()), static_cast<float>(r.z()),
                           static_cast<float>(r.w())});
      }
      samplers.push_back(
          {{"input", input}, {"output", buf.floats(q, 4, "VEC4", 0, false)}, {"interpolation", "LINEAR"}});
      channels.push_back(
          {{"sampler", samplers.size() - 1}, {"target", {{"node", 1 + ch.joint}, {"path", "rotation"}}}});
    }
    if (!clip.rootTranslation.empty()) {
      std::vector<float> t;
      for (const Vec3& r : clip.rootTranslation) {
        const Vec3 p = m.centres[0] + r;  // the root node's translation is its centre in the bind pose
        t.insert(t.end(), {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())});
      }
      samplers.push_back(
          {{"input", input}, {"output", buf.floats(t, 3, "VEC3", 0, false)}, {"interpolation", "LINEAR"}});
      channels.push_back(
          {{"sampler", samplers.size() - 1}, {"target", {{"node", 1}, {"path", "translation"}}}});
    }
    const std::string fallback = source == &m.clip ? "motion" : "pose";
    animations.push_back(
        {{"name", clip.name.empty() ? fallback : clip.name}, {"samplers", samplers}, {"channels", channels}});
  }
  if (!animations.empty()) gltf["animations"] = animations;

  std::string& bin = buf.bin();
  while (bin.size() % 4)
    bin.push_back('\0');
  gltf["buffers"] = {{{"byteLength", bin.size()}}};
  gltf["bufferViews"] = buf.views();
  gltf["accessors"] = buf.accessors();
  std::string text = gltf.dump();
  while (text.size() % 4)
    text.push_back(' ');

  std::string out;
  const std::size_t total = 12 + 8 + text.size() + 8 + bin.size();
  if (total > std::numeric_limits<std::uint32_t>::max()) {
    return Error(ErrorCode::kUnsupported, "export: glb would exceed 4 GiB");
  }
  out.reserve(total);
  appendU32(out, kGlbMagic);
  appendU32(out, 2);
  appendU32(out, static_cast<std::uint32_t>(total));
  appendU32(out, static_cast<std::uint32_t>(text.size()));
  appendU32(out, kChunkJson);
  out += text;
  appendU32(out, static_cast<std::uint32_t>(bin.size()));
  appendU32(out, kChunkBin);
  out += bin;
  return out;
}

}  // namespace

Result<std::string> encodeGlb(const AvatarExport& avatar, const GlbExportOptions& options) {
  STATION_ASSIGN_OR_RETURN(const detail::Model model, detail::prepareModel(avatar));
  try {
    return buildGlb(model, options);
  } catch (const json::exception& e) {
    return Error(ErrorCode::kInternal, std::string("export: glTF JSON could not be built: ") + e.what());
  }
}

Status writeGlb(const std::filesystem::path& path, const AvatarExport& avatar,
                const GlbExportOptions& options) {
  STATION_ASSIGN_OR_RETURN(const std::string bytes, encodeGlb(avatar, options));
  STATION_TRY(writeFileAtomic(path, bytes));
  logger("export")->info("wrote {} ({} bytes, glTF 2.0 binary)", path.string(), bytes.size());
  return ok();
}

}  // namespace station::exporter
