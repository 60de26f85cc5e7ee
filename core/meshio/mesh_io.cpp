// Which code reads each format:
// - OBJ: a hand-written line parser in obj.cpp (groups, polygons fanned, relative indices).
// - PLY: a hand-written header and body parser in ply.cpp (ASCII and both binary byte orders).
// - STL: a hand-written parser in stl.cpp (binary detected by its exact size, ASCII otherwise).
// - VRML97 (.wrl, .wrz): a hand-written tokenizer and node-tree parser in vrml.cpp (gzip via core/fs.h).
// - X3D XML (.x3d, .x3dz): pugixml builds the XML tree, x3d.cpp walks the scene graph.
// Writers: encodePly / encodeObj in ply.cpp / obj.cpp, written to disk with writeFileAtomic.

#include "core/meshio/mesh_io.h"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "core/fs.h"
#include "core/log.h"
#include "core/meshio/detail.h"

namespace station {

namespace meshio_detail {

Error lineError(const std::string& name, std::size_t line, const std::string& message) {
  return Error(ErrorCode::kParse, name + ":" + std::to_string(line) + ": " + message);
}

Error byteError(const std::string& name, std::size_t offset, const std::string& message) {
  return Error(ErrorCode::kParse, name + ": byte " + std::to_string(offset) + ": " + message);
}

Error fileError(const std::string& name, const std::string& message) {
  return Error(ErrorCode::kParse, name + ": " + message);
}

bool parseDouble(std::string_view text, double& value) {
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  if (text.empty() || text.front() == '+') return false;
  const char* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), end, value, std::chars_format::general);
  if (ec == std::errc::result_out_of_range) {
    // from_chars leaves the value alone when out of range: underflow becomes 0, overflow infinity (which
    // callers refuse as non-finite). A positive decimal exponent means overflow.
    if (ptr != end) return false;
    std::size_t e = text.find_first_of("eE");
    bool overflow = e == std::string_view::npos || (e + 1 < text.size() && text[e + 1] != '-');
    bool negative = text.front() == '-';
    value = overflow ? (negative ? -HUGE_VAL : HUGE_VAL) : 0.0;
    return true;
  }
  return ec == std::errc() && ptr == end;
}

bool parseInt64(std::string_view text, std::int64_t& value, bool allowHex) {
  bool negative = false;
  if (!text.empty() && (text.front() == '+' || text.front() == '-')) {
    negative = text.front() == '-';
    text.remove_prefix(1);
  }
  int base = 10;
  if (allowHex && text.size() > 2 && text[0] == '0' && (text[1] == 'x' || text[1] == 'X')) {
    base = 16;
    text.remove_prefix(2);
  }
  if (text.empty() || text.front() == '-' || text.front() == '+') return false;
  std::uint64_t magnitude = 0;
  const char* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), end, magnitude, base);
  if (ec != std::errc() || ptr != end) return false;
  if (magnitude > static_cast<std::uint64_t>(INT64_MAX)) return false;
  value = negative ? -static_cast<std::int64_t>(magnitude) : static_cast<std::int64_t>(magnitude);
  return true;
}

Status finishMesh(Mesh& mesh, const std::string& name) {
  if (mesh.triangles.empty()) return fileError(name, "contains no triangles");
  for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
    if (!mesh.positions[i].allFinite()) {
      return fileError(name, "vertex " + std::to_string(i) + " has a coordinate that is not finite");
    }
  }
  const std::size_t n = mesh.positions.size();
  for (const Tri& t : mesh.triangles) {
    if (t[0] >= n || t[1] >= n || t[2] >= n) {
      return Error(ErrorCode::kInternal, name + ": reader produced an out-of-range index");
    }
  }
  if (!mesh.normals.empty() && mesh.normals.size() != n) mesh.normals.clear();
  if (!mesh.colours.empty() && mesh.colours.size() != n) mesh.colours.clear();
  if (!mesh.uvs.empty() && mesh.uvs.size() != n) mesh.uvs.clear();
  if (!mesh.triangleGroup.empty() && mesh.triangleGroup.size() != mesh.triangles.size()) {
    mesh.triangleGroup.clear();
    mesh.groupNames.clear();
  }
  return ok();
}

}  // namespace meshio_detail

namespace {

std::string lowerCase(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

bool endsWith(const std::string& text, const std::string& suffix) {
  return text.size() >= suffix.size() &&
         text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

Result<MeshFormat> meshFormatFromPath(const std::filesystem::path& path) {
  std::string file = lowerCase(path.filename().string());
  if (endsWith(file, ".gz")) file.resize(file.size() - 3);
  if (endsWith(file, ".obj")) return MeshFormat::kObj;
  if (endsWith(file, ".ply")) return MeshFormat::kPly;
  if (endsWith(file, ".stl")) return MeshFormat::kStl;
  if (endsWith(file, ".wrl") || endsWith(file, ".wrz") || endsWith(file, ".vrml")) return MeshFormat::kVrml;
  if (endsWith(file, ".x3d") || endsWith(file, ".x3dz")) return MeshFormat::kX3d;
  return Error(
      ErrorCode::kInvalidArgument,
      path.string() + ": unknown mesh file extension (expected .obj .ply .stl .wrl .wrz .x3d .x3dz)");
}

const char* meshFormatName(MeshFormat format) {
  switch (format) {
    case MeshFormat::kObj:
      return "OBJ";
    case MeshFormat::kPly:
      return "PLY";
    case MeshFormat::kStl:
      return "STL";
    case MeshFormat::kVrml:
      return "VRML97";
    case MeshFormat::kX3d:
      return "X3D";
  }
  return "unknown";
}

Result<Mesh> readMesh(const std::filesystem::path& path, const MeshReadLimits& limits) {
  STATION_ASSIGN_OR_RETURN(MeshFormat format, meshFormatFromPath(path));
  STATION_ASSIGN_OR_RETURN(std::string data, readMaybeGzip(path));
  auto mesh = readMeshFromMemory(data, format, path.string(), limits);
  if (mesh) {
    logger("meshio")->debug("read {} ({}): {} vertices, {} triangles", path.string(), meshFormatName(format),
                            mesh->vertexCount(), mesh->triangleCount());
  }
  return mesh;
}

Result<Mesh> readMeshFromMemory(std::string_view data, MeshFormat format, const std::string& name,
                                const MeshReadLimits& limits) {
  std::string inflated;
  if (meshio_detail::looksGzipped(data)) {
    STATION_ASSIGN_OR_RETURN(inflated, gunzip(data, name, meshio_detail::kMaxInflatedBytes));
    data = inflated;
  }
  switch (format) {
    case MeshFormat::kObj:
      return readObj(data, name, limits);
    case MeshFormat::kPly:
      return readPly(data, name, limits);
    case MeshFormat::kStl:
      return readStl(data, name, limits);
    case MeshFormat::kVrml:
      return readVrml(data, name, limits);
    case MeshFormat::kX3d:
      return readX3d(data, name, limits);
  }
  return Error(ErrorCode::kInvalidArgument, name + ": unknown mesh format");
}

Status writePly(const std::filesystem::path& path, const Mesh& mesh, const PlyWriteOptions& options) {
  if (mesh.empty())
    return Error(ErrorCode::kInvalidArgument, path.string() + ": refusing to write an empty mesh");
  return writeFileAtomic(path, encodePly(mesh, options));
}

Status writeObj(const std::filesystem::path& path, const Mesh& mesh) {
  if (mesh.empty())
    return Error(ErrorCode::kInvalidArgument, path.string() + ": refusing to write an empty mesh");
  return writeFileAtomic(path, encodeObj(mesh));
}

}  // namespace station
