// libFuzzer entry point: readX3d on arbitrary bytes must return a mesh or an error, never crash or hang.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "core/meshio/mesh_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // Tighter limits than the defaults keep instancing (USE) and huge declared counts within the fuzzer's
  // memory.
  station::MeshReadLimits limits;
  limits.maxVertices = 1'000'000;
  limits.maxTriangles = 2'000'000;
  auto mesh =
      station::readX3d(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.x3d", limits);
  if (mesh) {
    for (const station::Tri& t : mesh->triangles) {
      if (t[0] >= mesh->vertexCount() || t[1] >= mesh->vertexCount() || t[2] >= mesh->vertexCount())
        __builtin_trap();
    }
  }
  return 0;
}
