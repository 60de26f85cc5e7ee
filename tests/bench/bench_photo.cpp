// Photo-cloning speed on one MakeHuman body (male_average, A-pose) in the photo bench's booth framing (6
// photos from 5 m, 2.2 m framed): the whole stage as the station runs it (default options: silhouettes,
// features, posture, rough and fine fit, hands, head and face, texture), with the stage's own split per
// step as counters. The booth (MakeHuman load, photo rendering) is built once and not measured. Skips when
// the shared data is absent.
#include <benchmark/benchmark.h>

#include <memory>
#include <vector>

#include "fitting/body/generic_body.h"
#include "fitting/photo/photo_clone.h"
#include "sim/booth.h"
#include "tests/fitting/photo/booth_views.h"
#include "tests/support/test_data.h"

namespace station {
namespace {

// The photo views of the benchmark's booth, built once per binary; empty without shared data.
const std::vector<photo::PhotoView>& benchViews() {
  static const std::vector<photo::PhotoView> views = []() -> std::vector<photo::PhotoView> {
    const auto skel = testing::sharedDataFile("bodies/makehuman/default.mhskel");
    if (!skel) return {};
    auto booth =
        sim::SimBooth::create(photo::testing::makeHumanPhotoBooth(skel->parent_path(), "male_average"));
    if (!booth) return {};
    return photo::testing::viewsOf(**booth);
  }();
  return views;
}

void BM_PhotoClone(benchmark::State& state) {
  const std::vector<photo::PhotoView>& views = benchViews();
  if (views.empty()) {
    state.SkipWithError("shared data bodies/makehuman not found (or the booth failed)");
    return;
  }
  const body::GenericBody& generic = body::buildGenericBody();
  const photo::PhotoOptions options;
  photo::PhotoTimings sum;
  for (auto _ : state) {
    auto r = photo::photoClone(generic, views, options);
    if (!r) {
      state.SkipWithError(r.error().toString().c_str());
      return;
    }
    sum.silhouettes += r->timings.silhouettes;
    sum.features += r->timings.features;
    sum.shape += r->timings.shape;
    sum.face += r->timings.face;
    sum.texture += r->timings.texture;
    benchmark::DoNotOptimize(r->body.restPositions.data());
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["silhouettes_ms"] = sum.silhouettes / n;
  state.counters["features_ms"] = sum.features / n;
  state.counters["shape_ms"] = sum.shape / n;
  state.counters["face_ms"] = sum.face / n;
  state.counters["texture_ms"] = sum.texture / n;
}
BENCHMARK(BM_PhotoClone)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace station
