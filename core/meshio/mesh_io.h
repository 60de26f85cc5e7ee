#pragma once
// Mesh files: read OBJ, PLY, STL, VRML97 (.wrl/.wrz) and X3D XML; write binary PLY and OBJ.
// Every reader works on bytes in memory (so fuzzers and tests need no files) and names the source
// and the line or byte offset in its errors. No allocation is sized from an unchecked count.

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include "core/mesh.h"
#include "core/result.h"

namespace station {

enum class MeshFormat { kObj, kPly, kStl, kVrml, kX3d };

// Format from the file name's extension (.obj .ply .stl .wrl .wrz .x3d, any case; .wrl.gz and .x3dz too).
Result<MeshFormat> meshFormatFromPath(const std::filesystem::path& path);
const char* meshFormatName(MeshFormat format);

// Limits that protect against absurd or hostile files.
struct MeshReadLimits {
  std::size_t maxVertices = 50'000'000;    // refuse files declaring more vertices
  std::size_t maxTriangles = 100'000'000;  // refuse files declaring more triangles
  std::size_t maxPolygonVertices = 4096;   // refuse polygons with more corners
};

// Reads any supported file; gzip-compressed content (.wrz, .x3dz, .gz) is inflated first.
Result<Mesh> readMesh(const std::filesystem::path& path, const MeshReadLimits& limits = {});
// Reads bytes already in memory in the given format; `name` is used in error messages.
Result<Mesh> readMeshFromMemory(std::string_view data, MeshFormat format, const std::string& name,
                                const MeshReadLimits& limits = {});

// The individual readers (bytes in memory; `name` appears in errors).
Result<Mesh> readObj(std::string_view data, const std::string& name, const MeshReadLimits& limits = {});
Result<Mesh> readPly(std::string_view data, const std::string& name, const MeshReadLimits& limits = {});
Result<Mesh> readStl(std::string_view data, const std::string& name, const MeshReadLimits& limits = {});
Result<Mesh> readVrml(std::string_view data, const std::string& name, const MeshReadLimits& limits = {});
Result<Mesh> readX3d(std::string_view data, const std::string& name, const MeshReadLimits& limits = {});

struct PlyWriteOptions {
  bool binary = true;            // binary little endian; false writes ASCII
  bool normals = true;           // write normals when the mesh has them
  bool colours = true;           // write colours when the mesh has them
  bool uvs = true;               // write texture coordinates (s, t) when the mesh has them
  bool doublePositions = false;  // write x, y, z as double instead of float
};
// Writes PLY atomically (temp file + rename).
Status writePly(const std::filesystem::path& path, const Mesh& mesh, const PlyWriteOptions& options = {});
// Writes OBJ atomically, with groups as `g` and normals / UVs when present.
Status writeObj(const std::filesystem::path& path, const Mesh& mesh);
// Serialisers used by the writers, for tests and in-memory round trips.
std::string encodePly(const Mesh& mesh, const PlyWriteOptions& options = {});
std::string encodeObj(const Mesh& mesh);

}  // namespace station
