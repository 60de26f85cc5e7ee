#include <algorithm>
#include <bit>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include "core/meshio/detail.h"
#include "core/meshio/mesh_io.h"

namespace station {

using namespace meshio_detail;

namespace {

enum class PlyType { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

std::optional<PlyType> plyTypeFromName(std::string_view name) {
  if (name == "char" || name == "int8") return PlyType::kInt8;
  if (name == "uchar" || name == "uint8") return PlyType::kUint8;
  if (name == "short" || name == "int16") return PlyType::kInt16;
  if (name == "ushort" || name == "uint16") return PlyType::kUint16;
  if (name == "int" || name == "int32") return PlyType::kInt32;
  if (name == "uint" || name == "uint32") return PlyType::kUint32;
  if (name == "float" || name == "float32") return PlyType::kFloat32;
  if (name == "double" || name == "float64") return PlyType::kFloat64;
  return std::nullopt;
}

std::size_t plyTypeSize(PlyType type) {
  switch (type) {
    case PlyType::kInt8:
    case PlyType::kUint8:
      return 1;
    case PlyType::kInt16:
    case PlyType::kUint16:
      return 2;
    case PlyType::kInt32:
    case PlyType::kUint32:
    case PlyType::kFloat32:
      return 4;
    case PlyType::kFloat64:
      return 8;
  }
  return 1;
}

bool isIntegerType(PlyType type) {
  return type != PlyType::kFloat32 && type != PlyType::kFloat64;
}

// What a vertex property means to us.
enum class Role { kSkip, kX, kY, kZ, kNx, kNy, kNz, kRed, kGreen, kBlue, kU, kV };

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::kFloat32;
  bool isList = false;
  PlyType countType = PlyType::kUint8;
  Role role = Role::kSkip;
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> properties;
  std::size_t line = 0;
  int indexProperty = -1;  // face: the vertex_indices list
};

enum class PlyFormat { kAscii, kBinaryLittle, kBinaryBig };

Role vertexRole(const std::string& name) {
  if (name == "x") return Role::kX;
  if (name == "y") return Role::kY;
  if (name == "z") return Role::kZ;
  if (name == "nx") return Role::kNx;
  if (name == "ny") return Role::kNy;
  if (name == "nz") return Role::kNz;
  if (name == "red" || name == "diffuse_red" || name == "r") return Role::kRed;
  if (name == "green" || name == "diffuse_green" || name == "g") return Role::kGreen;
  if (name == "blue" || name == "diffuse_blue" || name == "b") return Role::kBlue;
  if (name == "u" || name == "s" || name == "texture_u" || name == "texture_s") return Role::kU;
  if (name == "v" || name == "t" || name == "texture_v" || name == "texture_t") return Role::kV;
  return Role::kSkip;
}

std::uint8_t colourByte(double value, PlyType type) {
  if (!isIntegerType(type)) value *= 255.0;
  if (type == PlyType::kUint16) value /= 257.0;
  if (!(value > 0.0)) return 0;
  if (value >= 255.0) return 255;
  return static_cast<std::uint8_t>(std::lround(value));
}

class PlyReader {
 public:
  PlyReader(std::string_view data, const std::string& name, const MeshReadLimits& limits)
      : data_(data), name_(name), limits_(limits) {}

  Result<Mesh> read() {
    STATION_TRY(parseHeader());
    STATION_TRY(checkSizes());
    pos_ = bodyStart_;
    line_ = bodyLine_;
    for (const PlyElement& element : elements_) {
      if (format_ == PlyFormat::kAscii) {
        STATION_TRY(readAsciiElement(element));
      } else {
        STATION_TRY(readBinaryElement(element));
      }
    }
    if (vertexElement_ < 0) return fileError(name_, "has no vertex element");
    STATION_TRY(finishMesh(mesh_, name_));
    return std::move(mesh_);
  }

 private:
  // ---- header ----
  Status parseHeader() {
    std::size_t pos = 0;
    std::size_t line = 0;
    bool sawFormat = false;
    std::vector<std::string_view> tokens;
    while (true) {
      if (pos >= data_.size()) return lineError(name_, line, "header ends before end_header");
      std::size_t end = data_.find('\n', pos);
      if (end == std::string_view::npos) return lineError(name_, line + 1, "header ends before end_header");
      std::string_view text = data_.substr(pos, end - pos);
      pos = end + 1;
      ++line;
      if (!text.empty() && text.back() == '\r') text.remove_suffix(1);
      tokens.clear();
      std::size_t i = 0;
      while (i < text.size()) {
        while (i < text.size() && isSpace(text[i]))
          ++i;
        std::size_t start = i;
        while (i < text.size() && !isSpace(text[i]))
          ++i;
        if (i > start) tokens.push_back(text.substr(start, i - start));
      }
      if (line == 1) {
        if (tokens.size() != 1 || tokens[0] != "ply")
          return lineError(name_, 1, "not a PLY file (expected 'ply')");
        continue;
      }
      if (tokens.empty()) continue;
      std::string_view keyword = tokens[0];
      if (keyword == "comment" || keyword == "obj_info") continue;
      if (keyword == "format") {
        if (tokens.size() != 3) return lineError(name_, line, "bad format line");
        if (tokens[1] == "ascii") {
          format_ = PlyFormat::kAscii;
        } else if (tokens[1] == "binary_little_endian") {
          format_ = PlyFormat::kBinaryLittle;
        } else if (tokens[1] == "binary_big_endian") {
          format_ = PlyFormat::kBinaryBig;
        } else {
          return lineError(name_, line, "unknown PLY format '" + std::string(tokens[1]) + "'");
        }
        if (tokens[2] != "1.0" && tokens[2] != "1") {
          return lineError(name_, line, "unsupported PLY version '" + std::string(tokens[2]) + "'");
        }
        sawFormat = true;
      } else if (keyword == "element") {
        if (tokens.size() != 3) return lineError(name_, line, "bad element line");
        std::int64_t count = 0;
        if (!parseInt64(tokens[2], count) || count < 0) {
          return lineError(name_, line, "bad element count '" + std::string(tokens[2]) + "'");
        }
        if (elements_.size() >= 64) return lineError(name_, line, "too many elements");
        PlyElement element;
        element.name = std::string(tokens[1]);
        element.count = static_cast<std::uint64_t>(count);
        element.line = line;
        elements_.push_back(std::move(element));
      } else if (keyword == "property") {
        if (elements_.empty()) return lineError(name_, line, "property before any element");
        PlyElement& element = elements_.back();
        if (element.properties.size() >= 256) return lineError(name_, line, "too many properties");
        PlyProperty property;
        if (tokens.size() == 5 && tokens[1] == "list") {
          auto countType = plyTypeFromName(tokens[2]);
          auto itemType = plyTypeFromName(tokens[3]);
          if (!countType || !itemType) return lineError(name_, line, "unknown property type in list");
          if (!isIntegerType(*countType))
            return lineError(name_, line, "list count type must be an integer type");
          property.isList = true;
          property.countType = *countType;
          property.type = *itemType;
          property.name = std::string(tokens[4]);
        } else if (tokens.size() == 3) {
          auto type = plyTypeFromName(tokens[1]);
          if (!type) return lineError(name_, line, "unknown property type '" + std::string(tokens[1]) + "'");
          property.type = *type;
          property.name = std::string(tokens[2]);
        } else {
          return lineError(name_, line, "bad property line");
        }
        element.properties.push_back(std::move(property));
      } else if (keyword == "end_header") {
        break;
      } else {
        return lineError(name_, line, "unknown header keyword '" + std::string(keyword) + "'");
      }
    }
    if (!sawFormat) return lineError(name_, line, "header has no format line");
    bodyStart_ = pos;
    bodyLine_ = line + 1;
    return resolveElements();
  }

  Status resolveElements() {
    for (std::size_t e = 0; e < elements_.size(); ++e) {
      PlyElement& element = elements_[e];
      if (element.count > 0 && element.properties.empty()) {
        return lineError(name_, element.line, "element '" + element.name + "' has no properties");
      }
      if (element.name == "vertex") {
        if (vertexElement_ >= 0) return lineError(name_, element.line, "second vertex element");
        vertexElement_ = static_cast<int>(e);
        bool x = false, y = false, z = false;
        for (PlyProperty& p : element.properties) {
          if (p.isList) continue;
          p.role = vertexRole(p.name);
          x |= p.role == Role::kX;
          y |= p.role == Role::kY;
          z |= p.role == Role::kZ;
          hasNormals_ |= p.role == Role::kNx;
          hasColours_ |= p.role == Role::kRed;
          hasUvs_ |= p.role == Role::kU;
        }
        if (!x || !y || !z) return lineError(name_, element.line, "vertex element lacks x, y or z");
        if (element.count > limits_.maxVertices) {
          return lineError(name_, element.line,
                           "declares " + std::to_string(element.count) + " vertices (limit " +
                               std::to_string(limits_.maxVertices) + ")");
        }
        vertexCount_ = element.count;
      } else if (element.name == "face") {
        if (faceElement_ >= 0) return lineError(name_, element.line, "second face element");
        faceElement_ = static_cast<int>(e);
        for (std::size_t p = 0; p < element.properties.size(); ++p) {
          const PlyProperty& property = element.properties[p];
          if (property.isList && (property.name == "vertex_indices" || property.name == "vertex_index")) {
            if (!isIntegerType(property.type)) {
              return lineError(name_, element.line, "vertex_indices must have an integer type");
            }
            element.indexProperty = static_cast<int>(p);
          }
        }
        if (element.indexProperty < 0 && element.count > 0) {
          return lineError(name_, element.line, "face element has no vertex_indices list");
        }
        if (element.count > limits_.maxTriangles) {
          return lineError(name_, element.line,
                           "declares " + std::to_string(element.count) + " faces (limit " +
                               std::to_string(limits_.maxTriangles) + ")");
        }
      }
    }
    return ok();
  }

  // Refuses declared counts that the bytes after the header cannot hold, before anything is reserved.
  Status checkSizes() {
    std::uint64_t remaining = data_.size() - bodyStart_;
    for (const PlyElement& element : elements_) {
      std::uint64_t minBytes = 0;
      for (const PlyProperty& p : element.properties) {
        if (format_ == PlyFormat::kAscii) {
          minBytes += 2;  // at least one character and one separator per value
        } else {
          minBytes += p.isList ? plyTypeSize(p.countType) : plyTypeSize(p.type);
        }
      }
      if (element.count == 0) continue;
      // The last value of an ASCII file may lack its separator.
      std::uint64_t slack = format_ == PlyFormat::kAscii ? 1 : 0;
      if (element.count > (remaining + slack) / minBytes) {
        return lineError(name_, element.line,
                         "declares " + std::to_string(element.count) + " " + element.name +
                             " elements (at least " + std::to_string(minBytes) + " bytes each) but only " +
                             std::to_string(remaining) + " bytes follow the header");
      }
      remaining -= std::min<std::uint64_t>(remaining, element.count * minBytes);
    }
    if (vertexElement_ >= 0) {
      mesh_.positions.reserve(vertexCount_);
      if (hasNormals_) mesh_.normals.reserve(vertexCount_);
      if (hasColours_) mesh_.colours.reserve(vertexCount_);
      if (hasUvs_) mesh_.uvs.reserve(vertexCount_);
    }
    if (faceElement_ >= 0) mesh_.triangles.reserve(elements_[faceElement_].count);
    return ok();
  }

  // ---- shared element handling ----
  struct VertexValues {
    double v[12] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  };

  void storeVertex(const VertexValues& values) {
    mesh_.positions.emplace_back(values.v[static_cast<int>(Role::kX)], values.v[static_cast<int>(Role::kY)],
                                 values.v[static_cast<int>(Role::kZ)]);
    if (hasNormals_) {
      mesh_.normals.emplace_back(static_cast<float>(values.v[static_cast<int>(Role::kNx)]),
                                 static_cast<float>(values.v[static_cast<int>(Role::kNy)]),
                                 static_cast<float>(values.v[static_cast<int>(Role::kNz)]));
    }
    if (hasColours_) {
      mesh_.colours.emplace_back(static_cast<std::uint8_t>(values.v[static_cast<int>(Role::kRed)]),
                                 static_cast<std::uint8_t>(values.v[static_cast<int>(Role::kGreen)]),
                                 static_cast<std::uint8_t>(values.v[static_cast<int>(Role::kBlue)]));
    }
    if (hasUvs_) {
      mesh_.uvs.emplace_back(static_cast<float>(values.v[static_cast<int>(Role::kU)]),
                             static_cast<float>(values.v[static_cast<int>(Role::kV)]));
    }
  }

  // Stores a value for a vertex role; colours are converted to bytes here so storeVertex can cast.
  static void assignRole(VertexValues& values, const PlyProperty& p, double value) {
    if (p.role == Role::kSkip) return;
    if (p.role == Role::kRed || p.role == Role::kGreen || p.role == Role::kBlue)
      value = colourByte(value, p.type);
    values.v[static_cast<int>(p.role)] = value;
  }

  static bool badVertex(const VertexValues& values) {
    for (Role r : {Role::kX, Role::kY, Role::kZ, Role::kNx, Role::kNy, Role::kNz, Role::kU, Role::kV}) {
      if (!std::isfinite(values.v[static_cast<int>(r)])) return true;
    }
    return false;
  }

  static std::string vertexProblem(std::uint64_t index) {
    return "vertex " + std::to_string(index) + " has a value that is not finite";
  }

  bool badIndex(double index) const {
    return !(index >= 0) || index >= static_cast<double>(vertexCount_) || index != std::floor(index);
  }

  std::string indexProblem(double index, std::uint64_t face) const {
    char buffer[32];
    auto [ptr, ec] = std::to_chars(buffer, buffer + sizeof buffer, index);
    std::string text(buffer, ec == std::errc() ? ptr : buffer);
    return "face " + std::to_string(face) + " has vertex index " + text + " but there are only " +
           std::to_string(vertexCount_) + " vertices";
  }

  bool badPolygon(std::uint64_t corners) const {
    return corners < 3 || corners > limits_.maxPolygonVertices ||
           mesh_.triangles.size() + (corners - 2) > limits_.maxTriangles;
  }

  std::string polygonProblem(std::uint64_t corners, std::uint64_t face) const {
    if (corners < 3) {
      return "face " + std::to_string(face) + " has " + std::to_string(corners) + " vertices (needs 3)";
    }
    if (corners > limits_.maxPolygonVertices) {
      return "face " + std::to_string(face) + " has " + std::to_string(corners) + " vertices (limit " +
             std::to_string(limits_.maxPolygonVertices) + ")";
    }
    return "more than " + std::to_string(limits_.maxTriangles) + " triangles";
  }

  // Faces whose only property is "list uchar int|uint vertex_indices" in the host's byte order: the common
  // layout of scanner files, read without the per-value type switch.
  template <class Index>
  Status readFacesFast(const PlyElement& element) {
    for (std::uint64_t i = 0; i < element.count; ++i) {
      if (pos_ >= data_.size()) return truncated(element, i);
      const std::size_t countOffset = pos_;
      const std::uint64_t count = static_cast<unsigned char>(data_[pos_++]);
      if (count > (data_.size() - pos_) / sizeof(Index)) return truncated(element, i);
      if (badPolygon(count)) return byteError(name_, countOffset, polygonProblem(count, i));
      polygon_.resize(count);
      for (std::uint64_t k = 0; k < count; ++k) {
        Index index;
        std::memcpy(&index, data_.data() + pos_, sizeof(Index));
        bool negative = false;
        if constexpr (std::is_signed_v<Index>) negative = index < 0;
        if (negative || static_cast<std::uint64_t>(index) >= vertexCount_) {
          return byteError(name_, pos_, indexProblem(static_cast<double>(index), i));
        }
        polygon_[k] = static_cast<std::uint32_t>(index);
        pos_ += sizeof(Index);
      }
      emitPolygon();
    }
    return ok();
  }

  void emitPolygon() {
    fanTriangulate(polygon_.size(), [&](std::size_t a, std::size_t b, std::size_t c) {
      mesh_.triangles.emplace_back(polygon_[a], polygon_[b], polygon_[c]);
    });
  }

  // ---- binary ----
  bool readBinary(PlyType type, double& value) {
    std::size_t size = plyTypeSize(type);
    if (data_.size() - pos_ < size) return false;
    unsigned char bytes[8];
    std::memcpy(bytes, data_.data() + pos_, size);
    pos_ += size;
    if ((format_ == PlyFormat::kBinaryBig) == (std::endian::native == std::endian::little)) {
      std::reverse(bytes, bytes + size);
    }
    switch (type) {
      case PlyType::kInt8: {
        std::int8_t x;
        std::memcpy(&x, bytes, 1);
        value = x;
        break;
      }
      case PlyType::kUint8:
        value = bytes[0];
        break;
      case PlyType::kInt16: {
        std::int16_t x;
        std::memcpy(&x, bytes, 2);
        value = x;
        break;
      }
      case PlyType::kUint16: {
        std::uint16_t x;
        std::memcpy(&x, bytes, 2);
        value = x;
        break;
      }
      case PlyType::kInt32: {
        std::int32_t x;
        std::memcpy(&x, bytes, 4);
        value = x;
        break;
      }
      case PlyType::kUint32: {
        std::uint32_t x;
        std::memcpy(&x, bytes, 4);
        value = x;
        break;
      }
      case PlyType::kFloat32: {
        float x;
        std::memcpy(&x, bytes, 4);
        value = x;
        break;
      }
      case PlyType::kFloat64: {
        std::memcpy(&value, bytes, 8);
        break;
      }
    }
    return true;
  }

  Error truncated(const PlyElement& element, std::uint64_t index) {
    return byteError(name_, data_.size(),
                     "file ends inside " + element.name + " " + std::to_string(index) + " of " +
                         std::to_string(element.count));
  }

  Status readBinaryElement(const PlyElement& element) {
    const bool isVertex = vertexElement_ >= 0 && &element == &elements_[vertexElement_];
    const bool isFace = faceElement_ >= 0 && &element == &elements_[faceElement_];
    const bool nativeOrder =
        (format_ == PlyFormat::kBinaryLittle) == (std::endian::native == std::endian::little);
    if (isFace && nativeOrder && element.properties.size() == 1 && element.properties[0].isList &&
        element.properties[0].countType == PlyType::kUint8) {
      if (element.properties[0].type == PlyType::kInt32) return readFacesFast<std::int32_t>(element);
      if (element.properties[0].type == PlyType::kUint32) return readFacesFast<std::uint32_t>(element);
    }
    for (std::uint64_t i = 0; i < element.count; ++i) {
      VertexValues values;
      std::size_t start = pos_;
      for (std::size_t p = 0; p < element.properties.size(); ++p) {
        const PlyProperty& property = element.properties[p];
        double value = 0;
        if (!property.isList) {
          if (!readBinary(property.type, value)) return truncated(element, i);
          if (isVertex) assignRole(values, property, value);
          continue;
        }
        std::size_t countOffset = pos_;
        if (!readBinary(property.countType, value)) return truncated(element, i);
        if (value < 0) {
          return byteError(name_, countOffset,
                           element.name + " " + std::to_string(i) + " has a negative list count");
        }
        auto count = static_cast<std::uint64_t>(value);
        std::size_t itemSize = plyTypeSize(property.type);
        if (count > (data_.size() - pos_) / itemSize) return truncated(element, i);
        if (isFace && static_cast<int>(p) == element.indexProperty) {
          if (badPolygon(count)) return byteError(name_, countOffset, polygonProblem(count, i));
          polygon_.clear();
          for (std::uint64_t k = 0; k < count; ++k) {
            std::size_t itemOffset = pos_;
            readBinary(property.type, value);
            if (badIndex(value)) return byteError(name_, itemOffset, indexProblem(value, i));
            polygon_.push_back(static_cast<std::uint32_t>(value));
          }
          emitPolygon();
        } else {
          pos_ += count * itemSize;
        }
      }
      if (isVertex) {
        if (badVertex(values)) return byteError(name_, start, vertexProblem(i));
        storeVertex(values);
      }
    }
    return ok();
  }

  // ---- ASCII ----
  // Next whitespace-separated token of the body; empty at the end of the data.
  std::string_view nextToken() {
    while (pos_ < data_.size() && isSpace(data_[pos_])) {
      if (data_[pos_] == '\n') ++line_;
      ++pos_;
    }
    std::size_t start = pos_;
    while (pos_ < data_.size() && !isSpace(data_[pos_]))
      ++pos_;
    return data_.substr(start, pos_ - start);
  }

  Status readAsciiValue(const PlyElement& element, std::uint64_t index, double& value) {
    std::string_view token = nextToken();
    if (token.empty()) {
      return lineError(name_, line_,
                       "file ends inside " + element.name + " " + std::to_string(index) + " of " +
                           std::to_string(element.count));
    }
    if (!parseDouble(token, value)) {
      return lineError(name_, line_,
                       "bad number '" + std::string(token.substr(0, 40)) + "' in " + element.name + " " +
                           std::to_string(index));
    }
    return ok();
  }

  Status readAsciiElement(const PlyElement& element) {
    const bool isVertex = vertexElement_ >= 0 && &element == &elements_[vertexElement_];
    const bool isFace = faceElement_ >= 0 && &element == &elements_[faceElement_];
    for (std::uint64_t i = 0; i < element.count; ++i) {
      VertexValues values;
      std::size_t startLine = line_;
      for (std::size_t p = 0; p < element.properties.size(); ++p) {
        const PlyProperty& property = element.properties[p];
        double value = 0;
        STATION_TRY(readAsciiValue(element, i, value));
        if (!property.isList) {
          if (isVertex) assignRole(values, property, value);
          continue;
        }
        if (value < 0 || value != std::floor(value) || value > static_cast<double>(data_.size())) {
          return lineError(name_, line_, element.name + " " + std::to_string(i) + " has a bad list count");
        }
        auto count = static_cast<std::uint64_t>(value);
        const bool indices = isFace && static_cast<int>(p) == element.indexProperty;
        if (indices) {
          if (badPolygon(count)) return lineError(name_, line_, polygonProblem(count, i));
          polygon_.clear();
        }
        for (std::uint64_t k = 0; k < count; ++k) {
          STATION_TRY(readAsciiValue(element, i, value));
          if (indices) {
            if (badIndex(value)) return lineError(name_, line_, indexProblem(value, i));
            polygon_.push_back(static_cast<std::uint32_t>(value));
          }
        }
        if (indices) emitPolygon();
      }
      if (isVertex) {
        if (badVertex(values)) return lineError(name_, startLine, vertexProblem(i));
        storeVertex(values);
      }
    }
    return ok();
  }

  std::string_view data_;
  const std::string& name_;
  const MeshReadLimits& limits_;
  PlyFormat format_ = PlyFormat::kAscii;
  std::vector<PlyElement> elements_;
  int vertexElement_ = -1;
  int faceElement_ = -1;
  std::uint64_t vertexCount_ = 0;
  bool hasNormals_ = false;
  bool hasColours_ = false;
  bool hasUvs_ = false;
  std::size_t bodyStart_ = 0;
  std::size_t bodyLine_ = 0;
  std::size_t pos_ = 0;
  std::size_t line_ = 0;
  std::vector<std::uint32_t> polygon_;
  Mesh mesh_;
};

template <class T>
void appendBinary(std::string& out, T value) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  if constexpr (std::endian::native == std::endian::big) std::reverse(bytes, bytes + sizeof(T));
  out.append(bytes, sizeof(T));
}

template <class T>
void appendText(std::string& out, T value) {
  char buffer[32];
  auto [ptr, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);
  out.append(buffer, ec == std::errc() ? ptr : buffer);
}

}  // namespace

Result<Mesh> readPly(std::string_view data, const std::string& name, const MeshReadLimits& limits) {
  return guardedRead(name, [&]() -> Result<Mesh> { return PlyReader(data, name, limits).read(); });
}

std::string encodePly(const Mesh& mesh, const PlyWriteOptions& options) {
  const bool normals = options.normals && mesh.hasNormals();
  const bool colours = options.colours && mesh.hasColours();
  const bool uvs = options.uvs && mesh.hasUvs();
  const bool binary = options.binary;
  const char* positionType = options.doublePositions ? "double" : "float";
  std::string out;
  out += "ply\n";
  out += binary ? "format binary_little_endian 1.0\n" : "format ascii 1.0\n";
  out += "comment written by station\n";
  out += "element vertex " + std::to_string(mesh.positions.size()) + "\n";
  for (const char* axis : {"x", "y", "z"})
    out += std::string("property ") + positionType + " " + axis + "\n";
  if (normals) out += "property float nx\nproperty float ny\nproperty float nz\n";
  if (colours) out += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  if (uvs) out += "property float s\nproperty float t\n";
  out += "element face " + std::to_string(mesh.triangles.size()) + "\n";
  out += "property list uchar uint vertex_indices\nend_header\n";

  std::size_t vertexBytes =
      (options.doublePositions ? 24 : 12) + (normals ? 12 : 0) + (colours ? 3 : 0) + (uvs ? 8 : 0);
  out.reserve(out.size() + (binary ? mesh.positions.size() * vertexBytes + mesh.triangles.size() * 13
                                   : mesh.positions.size() * 40 + mesh.triangles.size() * 24));
  for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
    const Vec3& p = mesh.positions[i];
    for (int k = 0; k < 3; ++k) {
      if (binary) {
        if (options.doublePositions) {
          appendBinary(out, p[k]);
        } else {
          appendBinary(out, static_cast<float>(p[k]));
        }
      } else {
        if (k > 0) out += ' ';
        if (options.doublePositions) {
          appendText(out, p[k]);
        } else {
          appendText(out, static_cast<float>(p[k]));
        }
      }
    }
    if (normals) {
      for (int k = 0; k < 3; ++k) {
        if (binary) {
          appendBinary(out, mesh.normals[i][k]);
        } else {
          out += ' ';
          appendText(out, mesh.normals[i][k]);
        }
      }
    }
    if (colours) {
      for (int k = 0; k < 3; ++k) {
        if (binary) {
          appendBinary(out, mesh.colours[i][k]);
        } else {
          out += ' ';
          appendText(out, static_cast<int>(mesh.colours[i][k]));
        }
      }
    }
    if (uvs) {
      for (int k = 0; k < 2; ++k) {
        if (binary) {
          appendBinary(out, mesh.uvs[i][k]);
        } else {
          out += ' ';
          appendText(out, mesh.uvs[i][k]);
        }
      }
    }
    if (!binary) out += '\n';
  }
  for (const Tri& t : mesh.triangles) {
    if (binary) {
      appendBinary(out, static_cast<std::uint8_t>(3));
      for (int k = 0; k < 3; ++k)
        appendBinary(out, t[k]);
    } else {
      out += '3';
      for (int k = 0; k < 3; ++k) {
        out += ' ';
        appendText(out, t[k]);
      }
      out += '\n';
    }
  }
  return out;
}

}  // namespace station
