// Animation costs: BVH parsing and retargeting of the CMU salsa clip, and skinning of the generic body on it
// (ns per vertex per frame, pose evaluation included).

#include <benchmark/benchmark.h>

#include <string>

#include "core/fs.h"
#include "fitting/animation/bvh.h"
#include "fitting/animation/retarget.h"
#include "fitting/animation/skinning.h"
#include "fitting/body/generic_body.h"
#include "tests/support/test_data.h"

namespace station::animation {
namespace {

constexpr const char* kSalsa = "motion/cmu/cmu_60_12_salsa_lead_scaled.bvh";

// The salsa clip retargeted to the H-Anim joints, or nullptr with the reason in `why`.
const Motion* salsaMotion(std::string& why) {
  static std::string error;
  static const Motion* motion = []() -> const Motion* {
    const auto path = station::testing::sharedDataFile(kSalsa);
    if (!path) {
      error = std::string("shared data ") + kSalsa + " not found (set STATION_DATA_DIR)";
      return nullptr;
    }
    const auto bvh = loadBvh(*path);
    if (!bvh) {
      error = bvh.error().message();
      return nullptr;
    }
    auto r = retargetBvh(*bvh);
    if (!r) {
      error = r.error().message();
      return nullptr;
    }
    return new Motion(std::move(r->motion));
  }();
  why = error;
  return motion;
}

struct BodyBinding {
  std::vector<SkinInfluence> influences;
  Skeleton skeleton;
};

const BodyBinding& genericBinding() {
  static const BodyBinding binding = [] {
    const body::GenericBody& b = body::buildGenericBody();
    BodyBinding out;
    out.skeleton = hanimSkeletonWithCentres(b.jointCentres);
    out.influences.resize(b.weights.size());
    for (std::size_t v = 0; v < b.weights.size(); ++v) {
      for (int k = 0; k < body::kMaxInfluences; ++k) {
        if (b.weights[v].joints[k] < 0) continue;
        out.influences[v].joints[k] = static_cast<std::uint16_t>(b.weights[v].joints[k]);
        out.influences[v].weights[k] = b.weights[v].weights[k];
      }
    }
    return out;
  }();
  return binding;
}

void runSkinning(benchmark::State& state, SkinningMethod method) {
  std::string why;
  const Motion* motion = salsaMotion(why);
  if (motion == nullptr) {
    state.SkipWithError(why.c_str());
    return;
  }
  const body::GenericBody& b = body::buildGenericBody();
  const BodyBinding& bind = genericBinding();
  const SkinBinding binding{b.skin.positions, b.skin.normals, bind.influences, bind.skeleton.centres};
  std::vector<Eigen::Isometry3d> world;
  SkinnedVertices out;
  std::size_t frame = 0, frames = 0;
  for (auto _ : state) {
    evaluatePose(bind.skeleton, motion->frame(frame), motion->rootTranslation[frame], world);
    if (!skin(binding, world, method, out)) {
      state.SkipWithError("skinning failed");
      return;
    }
    benchmark::DoNotOptimize(out.positions.data());
    frame = (frame + 1) % motion->frameCount;
    ++frames;
  }
  const double vertices = static_cast<double>(b.skin.positions.size());
  state.counters["vertices"] = vertices;
  // Skinned vertex-frames per second of wall time (skinning runs on all cores); ns per vertex per frame = 1e9
  // / this.
  state.counters["vertex_frames_per_s"] =
      benchmark::Counter(vertices * static_cast<double>(frames), benchmark::Counter::kIsRate);
}

void BM_SkinLbsGenericBodySalsa(benchmark::State& state) {
  runSkinning(state, SkinningMethod::kLinear);
}
BENCHMARK(BM_SkinLbsGenericBodySalsa)->Unit(benchmark::kMicrosecond)->UseRealTime();

void BM_SkinDqsGenericBodySalsa(benchmark::State& state) {
  runSkinning(state, SkinningMethod::kDualQuaternion);
}
BENCHMARK(BM_SkinDqsGenericBodySalsa)->Unit(benchmark::kMicrosecond)->UseRealTime();

void BM_ReadBvhSalsa(benchmark::State& state) {
  const auto path = station::testing::sharedDataFile(kSalsa);
  if (!path) {
    state.SkipWithError("shared data motion/cmu/cmu_60_12_salsa_lead_scaled.bvh not found");
    return;
  }
  const auto text = readFile(*path);
  if (!text) {
    state.SkipWithError(text.error().message().c_str());
    return;
  }
  for (auto _ : state) {
    auto bvh = readBvh(*text, "salsa.bvh");
    benchmark::DoNotOptimize(bvh);
  }
  state.counters["MB_per_s"] = benchmark::Counter(static_cast<double>(text->size()) * 1e-6,
                                                  benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_ReadBvhSalsa)->Unit(benchmark::kMillisecond);

void BM_RetargetSalsa(benchmark::State& state) {
  const auto path = station::testing::sharedDataFile(kSalsa);
  if (!path) {
    state.SkipWithError("shared data motion/cmu/cmu_60_12_salsa_lead_scaled.bvh not found");
    return;
  }
  const auto bvh = loadBvh(*path);
  if (!bvh) {
    state.SkipWithError(bvh.error().message().c_str());
    return;
  }
  for (auto _ : state) {
    auto r = retargetBvh(*bvh);
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_RetargetSalsa)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace station::animation
