// Export time per format for the generic avatar with the built-in walk (about 2.4 s of motion at 30 fps).

#include <benchmark/benchmark.h>

#include "fitting/animation/default_motion.h"
#include "fitting/export/export.h"

namespace {

using namespace station;

const animation::Motion& benchWalk() {
  static const animation::Motion motion = *animation::defaultMotion();
  return motion;
}

template <class Encode>
void runEncode(benchmark::State& state, Encode encode) {
  const exporter::AvatarExport avatar = exporter::genericAvatar(&benchWalk());
  std::size_t bytes = 0;
  for (auto _ : state) {
    auto result = encode(avatar);
    if (!result) {
      state.SkipWithError(result.error().toString().c_str());
      return;
    }
    bytes = result->size();
    benchmark::DoNotOptimize(result->data());
  }
  state.counters["bytes"] = static_cast<double>(bytes);
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes));
}

void BM_ExportWrl(benchmark::State& state) {
  runEncode(state, [](const exporter::AvatarExport& a) { return exporter::encodeWrl(a); });
}
void BM_ExportX3d(benchmark::State& state) {
  runEncode(state, [](const exporter::AvatarExport& a) { return exporter::encodeX3d(a); });
}
void BM_ExportGlb(benchmark::State& state) {
  runEncode(state, [](const exporter::AvatarExport& a) { return exporter::encodeGlb(a); });
}
void BM_PosedMesh(benchmark::State& state) {
  const exporter::AvatarExport avatar = exporter::genericAvatar(&benchWalk());
  for (auto _ : state) {
    auto mesh = exporter::posedMeshAt(avatar, 0.4);
    if (!mesh) {
      state.SkipWithError(mesh.error().toString().c_str());
      return;
    }
    benchmark::DoNotOptimize(mesh->positions.data());
  }
}

BENCHMARK(BM_ExportWrl)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ExportX3d)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ExportGlb)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PosedMesh)->Unit(benchmark::kMillisecond);

}  // namespace
