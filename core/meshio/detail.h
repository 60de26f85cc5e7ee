#pragma once
// Private helpers shared by the mesh readers: error builders, number parsing, mesh accumulation.

#include <charconv>
#include <cmath>
#include <cstdint>
#include <exception>
#include <new>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "core/meshio/mesh_io.h"

namespace station::meshio_detail {

// "name:line: message" for text formats.
Error lineError(const std::string& name, std::size_t line, const std::string& message);
// "name: byte offset: message" for binary formats.
Error byteError(const std::string& name, std::size_t offset, const std::string& message);
// "name: message" when no position applies.
Error fileError(const std::string& name, const std::string& message);

// Parses a decimal floating-point number (leading '+' allowed); false when not a whole number token.
bool parseDouble(std::string_view text, double& value);
// Parses a decimal (or 0x hexadecimal when allowHex) integer; false when not a whole integer token.
bool parseInt64(std::string_view text, std::int64_t& value, bool allowHex = false);

// True for ASCII whitespace (space, tab, CR, LF, VT, FF).
inline bool isSpace(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f';
}

// True when the bytes start with the gzip magic number.
inline bool looksGzipped(std::string_view data) {
  return data.size() >= 2 && static_cast<unsigned char>(data[0]) == 0x1f &&
         static_cast<unsigned char>(data[1]) == 0x8b;
}

// Largest inflated size the readers accept from gzip content held in memory.
inline constexpr std::uintmax_t kMaxInflatedBytes = 2ull << 30;

// Splits a polygon (corner indices into `out`) into a triangle fan; caller checks corner count >= 3.
template <class Emit>
void fanTriangulate(std::size_t corners, Emit&& emit) {
  for (std::size_t i = 1; i + 1 < corners; ++i)
    emit(0, i, i + 1);
}

// Collects triangles with per-triangle group names into a Mesh (groups indexed by first appearance).
class GroupTable {
 public:
  // The index of a group name, adding it when new.
  std::int32_t indexOf(const std::string& name, Mesh& mesh) {
    auto it = index_.find(name);
    if (it != index_.end()) return it->second;
    auto index = static_cast<std::int32_t>(mesh.groupNames.size());
    mesh.groupNames.push_back(name);
    index_.emplace(name, index);
    return index;
  }

 private:
  std::unordered_map<std::string, std::int32_t> index_;
};

// Final checks every reader applies: at least one triangle, finite positions, consistent attributes.
Status finishMesh(Mesh& mesh, const std::string& name);

// Runs a reader body, turning any escaping exception into an Error naming the source.
template <class Body>
Result<Mesh> guardedRead(const std::string& name, Body&& body) noexcept {
  try {
    return body();
  } catch (const std::bad_alloc&) {
    return fileError(name, "out of memory while reading (file too large or corrupt)");
  } catch (const std::exception& e) {
    return fileError(name, std::string("unexpected failure while reading: ") + e.what());
  } catch (...) {
    return fileError(name, "unexpected failure while reading");
  }
}

}  // namespace station::meshio_detail
