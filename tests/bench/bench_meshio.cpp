// Mesh I/O throughput: PLY (binary and ASCII) and OBJ reads of a generated 1M-triangle sphere, and the
// MakeHuman base body from the shared data when present.

#include <benchmark/benchmark.h>

#include <cmath>
#include <string>

#include "core/fs.h"
#include "core/meshio/mesh_io.h"
#include "tests/support/test_data.h"

namespace station {
namespace {

// A UV sphere of radius 1 m with rings x segments quads: 500 x 1000 quads = 1,000,000 triangles.
Mesh makeSphere(int rings, int segments) {
  Mesh mesh;
  const double pi = std::acos(-1.0);
  for (int r = 0; r <= rings; ++r) {
    const double theta = pi * r / rings;
    for (int s = 0; s < segments; ++s) {
      const double phi = 2 * pi * s / segments;
      mesh.positions.emplace_back(std::sin(theta) * std::cos(phi), std::cos(theta),
                                  std::sin(theta) * std::sin(phi));
    }
  }
  for (int r = 0; r < rings; ++r) {
    for (int s = 0; s < segments; ++s) {
      const auto a = static_cast<std::uint32_t>(r * segments + s);
      const auto b = static_cast<std::uint32_t>(r * segments + (s + 1) % segments);
      const auto c = a + static_cast<std::uint32_t>(segments);
      const auto d = b + static_cast<std::uint32_t>(segments);
      mesh.triangles.emplace_back(a, b, d);
      mesh.triangles.emplace_back(a, d, c);
    }
  }
  return mesh;
}

const Mesh& sphere() {
  static const Mesh mesh = makeSphere(500, 1000);
  return mesh;
}

void runRead(benchmark::State& state, const std::string& data, MeshFormat format, const char* name) {
  std::size_t triangles = 0;
  for (auto _ : state) {
    auto mesh = readMeshFromMemory(data, format, name);
    if (!mesh) {
      state.SkipWithError(mesh.error().message().c_str());
      return;
    }
    triangles = mesh->triangleCount();
    benchmark::DoNotOptimize(mesh->positions.data());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * data.size()));
  state.counters["triangles"] = static_cast<double>(triangles);
  state.counters["MB"] = static_cast<double>(data.size()) / 1e6;
}

void BM_ReadPlyBinary(benchmark::State& state) {
  static const std::string data = encodePly(sphere());
  runRead(state, data, MeshFormat::kPly, "sphere.ply");
}
BENCHMARK(BM_ReadPlyBinary)->Unit(benchmark::kMillisecond);

void BM_ReadPlyAscii(benchmark::State& state) {
  PlyWriteOptions options;
  options.binary = false;
  static const std::string data = encodePly(sphere(), options);
  runRead(state, data, MeshFormat::kPly, "sphere_ascii.ply");
}
BENCHMARK(BM_ReadPlyAscii)->Unit(benchmark::kMillisecond);

void BM_ReadObj(benchmark::State& state) {
  static const std::string data = encodeObj(sphere());
  runRead(state, data, MeshFormat::kObj, "sphere.obj");
}
BENCHMARK(BM_ReadObj)->Unit(benchmark::kMillisecond);

void BM_ReadMakehumanObj(benchmark::State& state) {
  auto path = testing::sharedDataFile("bodies/makehuman/base_body_only.obj");
  if (!path) {
    state.SkipWithError("shared data bodies/makehuman/base_body_only.obj not found (set STATION_DATA_DIR)");
    return;
  }
  auto data = readFile(*path);
  if (!data) {
    state.SkipWithError(data.error().message().c_str());
    return;
  }
  runRead(state, *data, MeshFormat::kObj, "base_body_only.obj");
}
BENCHMARK(BM_ReadMakehumanObj)->Unit(benchmark::kMillisecond);

void BM_EncodePlyBinary(benchmark::State& state) {
  std::size_t bytes = 0;
  for (auto _ : state) {
    std::string data = encodePly(sphere());
    bytes = data.size();
    benchmark::DoNotOptimize(data.data());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes));
}
BENCHMARK(BM_EncodePlyBinary)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace station
