// Simulated booth rates on a MakeHuman body (male_average preset): the renderer's depth pass in rays/s next
// to the raw ray caster's batch rate on the same mesh and rays (the ratio is the renderer's overhead), and
// one full capture: 8 towers x 2 heights at 640x480 (ideal + structured-light degradation) plus 6 photos
// at 1280x960. Skips when the shared data is absent.
#include <benchmark/benchmark.h>

#include <memory>
#include <optional>

#include "core/render/render.h"
#include "sim/booth.h"
#include "tests/support/test_data.h"

namespace station {
namespace {

// The booth options of the benchmark, or nullopt without shared data.
std::optional<sim::SimOptions> benchOptions() {
  const auto skel = testing::sharedDataFile("bodies/makehuman/default.mhskel");
  if (!skel) return std::nullopt;
  sim::SimOptions o;
  o.body.source = sim::BodySource::kMakeHuman;
  o.body.makehumanDir = skel->parent_path();
  o.body.makehumanPreset = "male_average";
  o.rig.preset = sim::RigPreset::kTowers8x2;
  o.noisePreset = "structured-light";
  o.noise = *sim::noisePreset(o.noisePreset);
  return o;
}

// One booth for the whole binary (loading MakeHuman is not what is measured).
std::shared_ptr<const sim::SimBooth> benchBooth() {
  static const std::shared_ptr<const sim::SimBooth> booth = []() -> std::shared_ptr<const sim::SimBooth> {
    auto o = benchOptions();
    if (!o) return nullptr;
    auto b = sim::SimBooth::create(*o);
    return b ? std::shared_ptr<const sim::SimBooth>(*b) : nullptr;
  }();
  return booth;
}

void BM_SimRenderDepth(benchmark::State& state) {
  auto booth = benchBooth();
  if (!booth) {
    state.SkipWithError("shared data bodies/makehuman not found");
    return;
  }
  const CameraModel& camera = booth->rig().heads[0].camera;
  for (auto _ : state) {
    auto r = renderDepth(booth->body().mesh, booth->caster(), camera);
    benchmark::DoNotOptimize(r);
  }
  state.SetItemsProcessed(state.iterations() * camera.width * camera.height);
}
BENCHMARK(BM_SimRenderDepth)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_SimRawCasterSameRays(benchmark::State& state) {
  auto booth = benchBooth();
  if (!booth) {
    state.SkipWithError("shared data bodies/makehuman not found");
    return;
  }
  const CameraModel& camera = booth->rig().heads[0].camera;
  std::vector<Ray> rays;
  for (int y = 0; y < camera.height; ++y) {
    for (int x = 0; x < camera.width; ++x) {
      Ray r;
      r.origin = camera.centreWorld().cast<float>();
      r.direction = camera.rayWorld({x + 0.5, y + 0.5}).cast<float>();
      rays.push_back(r);
    }
  }
  std::vector<Hit> hits(rays.size());
  for (auto _ : state) {
    booth->caster().closestHits(rays, hits);
    benchmark::DoNotOptimize(hits.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(rays.size()));
}
BENCHMARK(BM_SimRawCasterSameRays)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_SimFullCapture(benchmark::State& state) {
  auto o = benchOptions();
  if (!o) {
    state.SkipWithError("shared data bodies/makehuman not found");
    return;
  }
  auto booth = benchBooth();
  for (auto _ : state) {
    // A fresh booth per iteration sharing the loaded body: nothing cached, every frame and photo rendered.
    auto fresh = sim::SimBooth::create(booth->body(), *o);
    if (!fresh) {
      state.SkipWithError(fresh.error().toString().c_str());
      return;
    }
    for (std::size_t h = 0; h < (*fresh)->rig().heads.size(); ++h) {
      auto f = (*fresh)->rangeFrame(h, 0);
      benchmark::DoNotOptimize(f);
    }
    for (std::size_t p = 0; p < (*fresh)->rig().photos.size(); ++p) {
      auto photo = (*fresh)->photo(p);
      benchmark::DoNotOptimize(photo);
    }
  }
}
BENCHMARK(BM_SimFullCapture)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

void BM_SimBuiltinBody(benchmark::State& state) {
  sim::BodyOptions o;
  for (auto _ : state) {
    auto b = sim::loadBody(o);
    benchmark::DoNotOptimize(b);
  }
}
BENCHMARK(BM_SimBuiltinBody)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);

}  // namespace
}  // namespace station
