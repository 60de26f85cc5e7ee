#include <algorithm>
#include <charconv>
#include <cstdint>
#include <string>
#include <vector>

#include "core/meshio/detail.h"
#include "core/meshio/mesh_io.h"

namespace station {

using namespace meshio_detail;

namespace {

// Splits a line into whitespace-separated tokens without allocating strings.
std::size_t splitTokens(std::string_view line, std::vector<std::string_view>& tokens) {
  tokens.clear();
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && isSpace(line[i]))
      ++i;
    std::size_t start = i;
    while (i < line.size() && !isSpace(line[i]))
      ++i;
    if (i > start) tokens.push_back(line.substr(start, i - start));
  }
  return tokens.size();
}

std::string_view trim(std::string_view text) {
  while (!text.empty() && isSpace(text.front()))
    text.remove_prefix(1);
  while (!text.empty() && isSpace(text.back()))
    text.remove_suffix(1);
  return text;
}

// Resolves a 1-based or negative (relative) OBJ index against the count defined so far.
bool resolveIndex(std::int64_t index, std::size_t defined, std::uint32_t& out) {
  if (index > 0 && static_cast<std::uint64_t>(index) <= defined) {
    out = static_cast<std::uint32_t>(index - 1);
    return true;
  }
  if (index < 0 && static_cast<std::uint64_t>(-index) <= defined) {
    out = static_cast<std::uint32_t>(static_cast<std::int64_t>(defined) + index);
    return true;
  }
  return false;
}

struct Corner {
  std::uint32_t position = 0;
  std::int64_t uv = -1;      // index into the vt list, -1 when absent
  std::int64_t normal = -1;  // index into the vn list, -1 when absent
};

class ObjReader {
 public:
  ObjReader(std::string_view data, const std::string& name, const MeshReadLimits& limits)
      : data_(data), name_(name), limits_(limits) {}

  Result<Mesh> read() {
    std::size_t pos = 0;
    while (pos < data_.size()) {
      std::size_t end = data_.find('\n', pos);
      if (end == std::string_view::npos) end = data_.size();
      ++line_;
      STATION_TRY(parseLine(data_.substr(pos, end - pos)));
      pos = end + 1;
    }
    return finish();
  }

 private:
  Status parseLine(std::string_view line) {
    std::size_t hash = line.find('#');
    if (hash != std::string_view::npos) line = line.substr(0, hash);
    if (splitTokens(line, tokens_) == 0) return ok();
    std::string_view keyword = tokens_[0];
    if (keyword == "v") return parseVertex();
    if (keyword == "vt") return parseTexCoord();
    if (keyword == "vn") return parseNormal();
    if (keyword == "f" || keyword == "fo") return parseFace();
    if (keyword == "g" || keyword == "o") {
      std::string_view rest = trim(line.substr(line.find(keyword) + keyword.size()));
      groupName_ = rest.empty() ? std::string("default") : std::string(rest);
      sawGroups_ = true;
      currentGroup_ = -1;
      return ok();
    }
    // usemtl, mtllib, s, l, p, curves and anything else carry no triangle geometry.
    return ok();
  }

  Status parseNumbers(std::size_t first, std::size_t count, double* out, const char* what) {
    for (std::size_t i = 0; i < count; ++i) {
      if (!parseDouble(tokens_[first + i], out[i])) {
        return lineError(name_, line_,
                         std::string("bad number '") + std::string(tokens_[first + i]) + "' in " + what);
      }
      if (!std::isfinite(out[i]))
        return lineError(name_, line_, std::string(what) + " has a value that is not finite");
    }
    return ok();
  }

  Status parseVertex() {
    if (tokens_.size() < 4) return lineError(name_, line_, "vertex needs 3 coordinates");
    if (positions_.size() >= limits_.maxVertices) {
      return lineError(name_, line_, "more than " + std::to_string(limits_.maxVertices) + " vertices");
    }
    double v[6] = {0, 0, 0, 0, 0, 0};
    // "v x y z r g b" is a common extension carrying per-vertex colour in [0,1].
    bool withColour = tokens_.size() == 7;
    STATION_TRY(parseNumbers(1, withColour ? 6 : 3, v, "vertex"));
    positions_.emplace_back(v[0], v[1], v[2]);
    if (withColour) {
      if (colours_.size() + 1 != positions_.size())
        colours_.resize(positions_.size() - 1, Rgb8(255, 255, 255));
      Rgb8 c;
      for (int k = 0; k < 3; ++k)
        c[k] = static_cast<std::uint8_t>(std::lround(std::clamp(v[3 + k], 0.0, 1.0) * 255.0));
      colours_.push_back(c);
      anyColour_ = true;
    }
    return ok();
  }

  Status parseTexCoord() {
    if (tokens_.size() < 2) return lineError(name_, line_, "texture coordinate needs at least 1 value");
    if (texCoords_.size() >= limits_.maxVertices)
      return lineError(name_, line_, "too many texture coordinates");
    double v[2] = {0, 0};
    STATION_TRY(parseNumbers(1, tokens_.size() >= 3 ? 2 : 1, v, "texture coordinate"));
    texCoords_.emplace_back(static_cast<float>(v[0]), static_cast<float>(v[1]));
    return ok();
  }

  Status parseNormal() {
    if (tokens_.size() < 4) return lineError(name_, line_, "normal needs 3 components");
    if (normalList_.size() >= limits_.maxVertices) return lineError(name_, line_, "too many normals");
    double v[3];
    STATION_TRY(parseNumbers(1, 3, v, "normal"));
    normalList_.emplace_back(static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2]));
    return ok();
  }

  Status parseCorner(std::string_view token, Corner& corner) {
    std::string_view parts[3];
    std::size_t count = 0;
    std::size_t start = 0;
    while (true) {
      std::size_t slash = token.find('/', start);
      if (count == 3) return lineError(name_, line_, "bad face corner '" + std::string(token) + "'");
      parts[count++] =
          token.substr(start, slash == std::string_view::npos ? std::string_view::npos : slash - start);
      if (slash == std::string_view::npos) break;
      start = slash + 1;
    }
    std::int64_t index = 0;
    if (!parseInt64(parts[0], index)) {
      return lineError(name_, line_, "bad vertex index '" + std::string(parts[0]) + "' in face");
    }
    if (!resolveIndex(index, positions_.size(), corner.position)) {
      return lineError(name_, line_,
                       "face refers to vertex " + std::to_string(index) + " but only " +
                           std::to_string(positions_.size()) + " vertices are defined before it");
    }
    corner.uv = -1;
    corner.normal = -1;
    if (count >= 2 && !parts[1].empty()) {
      std::uint32_t resolved = 0;
      if (!parseInt64(parts[1], index)) {
        return lineError(name_, line_, "bad texture index '" + std::string(parts[1]) + "' in face");
      }
      if (!resolveIndex(index, texCoords_.size(), resolved)) {
        return lineError(name_, line_,
                         "face refers to texture coordinate " + std::to_string(index) + " but only " +
                             std::to_string(texCoords_.size()) + " are defined before it");
      }
      corner.uv = resolved;
    }
    if (count == 3 && !parts[2].empty()) {
      std::uint32_t resolved = 0;
      if (!parseInt64(parts[2], index)) {
        return lineError(name_, line_, "bad normal index '" + std::string(parts[2]) + "' in face");
      }
      if (!resolveIndex(index, normalList_.size(), resolved)) {
        return lineError(name_, line_,
                         "face refers to normal " + std::to_string(index) + " but only " +
                             std::to_string(normalList_.size()) + " are defined before it");
      }
      corner.normal = resolved;
    }
    return ok();
  }

  Status parseFace() {
    std::size_t corners = tokens_.size() - 1;
    if (corners < 3)
      return lineError(name_, line_, "face has " + std::to_string(corners) + " corners (needs 3)");
    if (corners > limits_.maxPolygonVertices) {
      return lineError(name_, line_,
                       "face has " + std::to_string(corners) + " corners (limit " +
                           std::to_string(limits_.maxPolygonVertices) + ")");
    }
    if (mesh_.triangles.size() + (corners - 2) > limits_.maxTriangles) {
      return lineError(name_, line_, "more than " + std::to_string(limits_.maxTriangles) + " triangles");
    }
    face_.resize(corners);
    for (std::size_t i = 0; i < corners; ++i)
      STATION_TRY(parseCorner(tokens_[i + 1], face_[i]));
    // Positions are the vertex set; a vertex takes its uv / normal from the first corner that names it.
    for (const Corner& c : face_) {
      if (c.uv >= 0) {
        anyUv_ = true;
        if (uvOf_.size() <= c.position) uvOf_.resize(positions_.size(), -1);
        if (uvOf_[c.position] < 0) uvOf_[c.position] = c.uv;
      }
      if (c.normal >= 0) {
        anyNormal_ = true;
        if (normalOf_.size() <= c.position) normalOf_.resize(positions_.size(), -1);
        if (normalOf_[c.position] < 0) normalOf_[c.position] = c.normal;
      }
    }
    std::int32_t group = -1;
    if (sawGroups_) {
      if (currentGroup_ < 0) currentGroup_ = groups_.indexOf(groupName_, mesh_);
      group = currentGroup_;
    }
    fanTriangulate(corners, [&](std::size_t a, std::size_t b, std::size_t c) {
      mesh_.triangles.emplace_back(face_[a].position, face_[b].position, face_[c].position);
      if (sawGroups_) {
        if (mesh_.triangleGroup.size() + 1 != mesh_.triangles.size()) {
          // Faces before the first g/o go to "default".
          std::int32_t fallback = groups_.indexOf("default", mesh_);
          mesh_.triangleGroup.resize(mesh_.triangles.size() - 1, fallback);
        }
        mesh_.triangleGroup.push_back(group);
      }
    });
    return ok();
  }

  Result<Mesh> finish() {
    mesh_.positions = std::move(positions_);
    const std::size_t n = mesh_.positions.size();
    if (anyColour_) {
      colours_.resize(n, Rgb8(255, 255, 255));
      mesh_.colours = std::move(colours_);
    }
    if (anyUv_) {
      uvOf_.resize(n, -1);
      mesh_.uvs.assign(n, Vec2f::Zero());
      for (std::size_t i = 0; i < n; ++i) {
        if (uvOf_[i] >= 0) mesh_.uvs[i] = texCoords_[static_cast<std::size_t>(uvOf_[i])];
      }
    }
    if (anyNormal_) {
      normalOf_.resize(n, -1);
      mesh_.normals.assign(n, Vec3f::Zero());
      for (std::size_t i = 0; i < n; ++i) {
        if (normalOf_[i] >= 0) mesh_.normals[i] = normalList_[static_cast<std::size_t>(normalOf_[i])];
      }
    }
    STATION_TRY(finishMesh(mesh_, name_));
    return std::move(mesh_);
  }

  std::string_view data_;
  const std::string& name_;
  const MeshReadLimits& limits_;
  std::size_t line_ = 0;
  std::vector<std::string_view> tokens_;
  std::vector<Corner> face_;
  std::vector<Vec3> positions_;
  std::vector<Rgb8> colours_;
  std::vector<Vec2f> texCoords_;
  std::vector<Vec3f> normalList_;
  std::vector<std::int64_t> uvOf_;
  std::vector<std::int64_t> normalOf_;
  bool anyColour_ = false;
  bool anyUv_ = false;
  bool anyNormal_ = false;
  bool sawGroups_ = false;
  std::string groupName_ = "default";
  std::int32_t currentGroup_ = -1;
  GroupTable groups_;
  Mesh mesh_;
};

void appendNumber(std::string& out, double value) {
  char buffer[32];
  auto [ptr, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);
  out.append(buffer, ec == std::errc() ? ptr : buffer);
}

void appendNumber(std::string& out, float value) {
  char buffer[32];
  auto [ptr, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);
  out.append(buffer, ec == std::errc() ? ptr : buffer);
}

}  // namespace

Result<Mesh> readObj(std::string_view data, const std::string& name, const MeshReadLimits& limits) {
  return guardedRead(name, [&]() -> Result<Mesh> { return ObjReader(data, name, limits).read(); });
}

std::string encodeObj(const Mesh& mesh) {
  std::string out;
  out.reserve(mesh.positions.size() * 40 + mesh.triangles.size() * 30 + 64);
  out += "# written by station\n";
  const bool colours = mesh.hasColours();
  for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
    const Vec3& p = mesh.positions[i];
    out += "v ";
    appendNumber(out, p.x());
    out += ' ';
    appendNumber(out, p.y());
    out += ' ';
    appendNumber(out, p.z());
    if (colours) {
      for (int k = 0; k < 3; ++k) {
        out += ' ';
        appendNumber(out, mesh.colours[i][k] / 255.0);
      }
    }
    out += '\n';
  }
  const bool uvs = mesh.hasUvs();
  const bool normals = mesh.hasNormals();
  if (uvs) {
    for (const Vec2f& t : mesh.uvs) {
      out += "vt ";
      appendNumber(out, t.x());
      out += ' ';
      appendNumber(out, t.y());
      out += '\n';
    }
  }
  if (normals) {
    for (const Vec3f& n : mesh.normals) {
      out += "vn ";
      appendNumber(out, n.x());
      out += ' ';
      appendNumber(out, n.y());
      out += ' ';
      appendNumber(out, n.z());
      out += '\n';
    }
  }
  const bool groups = mesh.hasGroups();
  std::int32_t current = -2;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    if (groups && mesh.triangleGroup[t] != current) {
      current = mesh.triangleGroup[t];
      out += "g ";
      if (current >= 0 && static_cast<std::size_t>(current) < mesh.groupNames.size() &&
          !mesh.groupNames[current].empty()) {
        out += mesh.groupNames[current];
      } else {
        out += "default";
      }
      out += '\n';
    }
    out += 'f';
    for (int k = 0; k < 3; ++k) {
      std::string index = std::to_string(mesh.triangles[t][k] + 1ull);
      out += ' ';
      out += index;
      if (uvs || normals) {
        out += '/';
        if (uvs) out += index;
        if (normals) {
          out += '/';
          out += index;
        }
      }
    }
    out += '\n';
  }
  return out;
}

}  // namespace station
