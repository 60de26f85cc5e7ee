#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <cstring>
#include <string>
#include <unordered_map>
#include <vector>

#include "core/meshio/detail.h"
#include "core/meshio/mesh_io.h"

namespace station {

using namespace meshio_detail;

namespace {

constexpr std::size_t kStlHeaderBytes = 84;
constexpr std::size_t kStlTriangleBytes = 50;

// Merges vertices with bit-identical coordinates so the STL triangle soup becomes an indexed mesh.
class VertexWelder {
 public:
  explicit VertexWelder(Mesh& mesh) : mesh_(mesh) {}

  void reserve(std::size_t vertices) { index_.reserve(vertices); }

  std::uint32_t add(double x, double y, double z) {
    // -0.0 and 0.0 are the same point.
    if (x == 0.0) x = 0.0;
    if (y == 0.0) y = 0.0;
    if (z == 0.0) z = 0.0;
    Key key{std::bit_cast<std::uint64_t>(x), std::bit_cast<std::uint64_t>(y),
            std::bit_cast<std::uint64_t>(z)};
    auto [it, inserted] = index_.try_emplace(key, static_cast<std::uint32_t>(mesh_.positions.size()));
    if (inserted) mesh_.positions.emplace_back(x, y, z);
    return it->second;
  }

 private:
  using Key = std::array<std::uint64_t, 3>;
  struct KeyHash {
    std::size_t operator()(const Key& k) const {
      std::uint64_t h = k[0] * 0x9E3779B97F4A7C15ull;
      h ^= (k[1] + 0x632BE59BD9B4E019ull + (h << 6) + (h >> 2));
      h ^= (k[2] * 0xC2B2AE3D27D4EB4Full + (h << 6) + (h >> 2));
      return static_cast<std::size_t>(h ^ (h >> 31));
    }
  };
  Mesh& mesh_;
  std::unordered_map<Key, std::uint32_t, KeyHash> index_;
};

std::uint32_t readLe32(const char* p) {
  std::uint32_t value;
  std::memcpy(&value, p, 4);
  if constexpr (std::endian::native == std::endian::big) {
    value = (value >> 24) | ((value >> 8) & 0xff00u) | ((value << 8) & 0xff0000u) | (value << 24);
  }
  return value;
}

float readLeFloat(const char* p) {
  return std::bit_cast<float>(readLe32(p));
}

bool startsWithSolid(std::string_view data) {
  std::size_t i = 0;
  while (i < data.size() && isSpace(data[i]))
    ++i;
  return data.substr(i, 5) == "solid";
}

Result<Mesh> readBinaryStl(std::string_view data, const std::string& name, const MeshReadLimits& limits) {
  const std::uint32_t count = readLe32(data.data() + 80);
  if (count > limits.maxTriangles) {
    return byteError(name, 80,
                     "declares " + std::to_string(count) + " triangles (limit " +
                         std::to_string(limits.maxTriangles) + ")");
  }
  Mesh mesh;
  mesh.triangles.reserve(count);
  VertexWelder welder(mesh);
  welder.reserve(std::min<std::size_t>(count, limits.maxVertices));
  for (std::uint32_t t = 0; t < count; ++t) {
    const std::size_t offset = kStlHeaderBytes + std::size_t{t} * kStlTriangleBytes;
    const char* record = data.data() + offset;
    Tri tri;
    for (int k = 0; k < 3; ++k) {
      const char* v = record + 12 + 12 * k;
      float x = readLeFloat(v), y = readLeFloat(v + 4), z = readLeFloat(v + 8);
      if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) {
        return byteError(name, offset + 12 + 12 * k,
                         "triangle " + std::to_string(t) + " has a vertex coordinate that is not finite");
      }
      tri[k] = welder.add(x, y, z);
      if (mesh.positions.size() > limits.maxVertices) {
        return byteError(name, offset,
                         "more than " + std::to_string(limits.maxVertices) + " distinct vertices");
      }
    }
    mesh.triangles.push_back(tri);
  }
  STATION_TRY(finishMesh(mesh, name));
  return mesh;
}

class AsciiStlReader {
 public:
  AsciiStlReader(std::string_view data, const std::string& name, const MeshReadLimits& limits)
      : data_(data), name_(name), limits_(limits), welder_(mesh_) {}

  Result<Mesh> read() {
    std::string_view word = next();
    if (word != "solid") return lineError(name_, line_, "expected 'solid'");
    skipRestOfLine();  // the solid's name, which may contain spaces
    while (true) {
      word = next();
      if (word.empty()) return lineError(name_, line_, "file ends before 'endsolid'");
      if (word == "endsolid") {
        skipRestOfLine();
        // Several solids may follow each other in one file.
        word = next();
        if (word.empty()) break;
        if (word != "solid") return lineError(name_, line_, "expected 'solid' after 'endsolid'");
        skipRestOfLine();
        continue;
      }
      if (word != "facet")
        return lineError(name_, line_, "expected 'facet' or 'endsolid', found '" + clip(word) + "'");
      STATION_TRY(readFacet());
    }
    STATION_TRY(finishMesh(mesh_, name_));
    return std::move(mesh_);
  }

 private:
  static std::string clip(std::string_view text) { return std::string(text.substr(0, 40)); }

  std::string_view next() {
    while (pos_ < data_.size() && isSpace(data_[pos_])) {
      if (data_[pos_] == '\n') ++line_;
      ++pos_;
    }
    std::size_t start = pos_;
    while (pos_ < data_.size() && !isSpace(data_[pos_]))
      ++pos_;
    return data_.substr(start, pos_ - start);
  }

  void skipRestOfLine() {
    while (pos_ < data_.size() && data_[pos_] != '\n')
      ++pos_;
  }

  Status expect(std::string_view keyword) {
    std::string_view word = next();
    if (word != keyword) {
      return lineError(name_, line_, "expected '" + std::string(keyword) + "', found '" + clip(word) + "'");
    }
    return ok();
  }

  Status number(double& value) {
    std::string_view word = next();
    if (!parseDouble(word, value)) return lineError(name_, line_, "bad number '" + clip(word) + "'");
    if (!std::isfinite(value)) return lineError(name_, line_, "coordinate is not finite");
    return ok();
  }

  Status readFacet() {
    STATION_TRY(expect("normal"));
    double ignored;
    for (int k = 0; k < 3; ++k) {
      // Normals are recomputed from the triangles; some writers leave them as nan.
      std::string_view word = next();
      if (!parseDouble(word, ignored))
        return lineError(name_, line_, "bad normal component '" + clip(word) + "'");
    }
    STATION_TRY(expect("outer"));
    STATION_TRY(expect("loop"));
    polygon_.clear();
    while (true) {
      std::string_view word = next();
      if (word == "endloop") break;
      if (word != "vertex")
        return lineError(name_, line_, "expected 'vertex' or 'endloop', found '" + clip(word) + "'");
      double v[3];
      for (double& c : v)
        STATION_TRY(number(c));
      if (polygon_.size() >= limits_.maxPolygonVertices)
        return lineError(name_, line_, "facet has too many vertices");
      polygon_.push_back(welder_.add(v[0], v[1], v[2]));
      if (mesh_.positions.size() > limits_.maxVertices) return lineError(name_, line_, "too many vertices");
    }
    if (polygon_.size() < 3) {
      return lineError(name_, line_, "facet has " + std::to_string(polygon_.size()) + " vertices (needs 3)");
    }
    if (mesh_.triangles.size() + polygon_.size() - 2 > limits_.maxTriangles) {
      return lineError(name_, line_, "more than " + std::to_string(limits_.maxTriangles) + " triangles");
    }
    fanTriangulate(polygon_.size(), [&](std::size_t a, std::size_t b, std::size_t c) {
      mesh_.triangles.emplace_back(polygon_[a], polygon_[b], polygon_[c]);
    });
    return expect("endfacet");
  }

  std::string_view data_;
  const std::string& name_;
  const MeshReadLimits& limits_;
  std::size_t pos_ = 0;
  std::size_t line_ = 1;
  Mesh mesh_;
  VertexWelder welder_;
  std::vector<std::uint32_t> polygon_;
};

}  // namespace

Result<Mesh> readStl(std::string_view data, const std::string& name, const MeshReadLimits& limits) {
  return guardedRead(name, [&]() -> Result<Mesh> {
    const bool solid = startsWithSolid(data);
    if (data.size() >= kStlHeaderBytes) {
      const std::uint64_t count = readLe32(data.data() + 80);
      const bool sizeMatches = kStlHeaderBytes + count * kStlTriangleBytes == data.size();
      // Binary files may start with "solid" too; only the size decides. A text file whose size happens to
      // match is recognised by its count field, which in text holds no zero byte and no control byte.
      bool countIsText = true;
      for (std::size_t i = 80; i < 84; ++i) {
        auto c = static_cast<unsigned char>(data[i]);
        countIsText &= (c >= 32 && c < 127) || c == '\n' || c == '\r' || c == '\t';
      }
      if (sizeMatches && !(solid && countIsText)) return readBinaryStl(data, name, limits);
      if (!solid) {
        return byteError(name, 80,
                         "binary STL declares " + std::to_string(count) + " triangles (needs " +
                             std::to_string(kStlHeaderBytes + count * kStlTriangleBytes) +
                             " bytes) but the file has " + std::to_string(data.size()) + " bytes");
      }
    } else if (!solid) {
      return byteError(name, data.size(),
                       "file too short for a binary STL (84-byte header) and not ASCII STL");
    }
    return AsciiStlReader(data, name, limits).read();
  });
}

}  // namespace station
