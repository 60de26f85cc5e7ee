#include "tests/sim/fixtures.h"

#include <gtest/gtest.h>

#include <map>
#include <mutex>

namespace station::sim::testing {

const SimBody& coarseBody() {
  static const SimBody body = [] {
    BodyOptions o;
    o.builtinGridMetres = 0.018;
    auto b = loadBody(o);
    EXPECT_TRUE(b) << b.error().toString();
    return b ? std::move(*b) : SimBody{};
  }();
  return body;
}

SimOptions smallBoothOptions(const std::string& preset) {
  SimOptions o;
  o.body.builtinGridMetres = 0.018;
  o.rig.preset = RigPreset::kTowers4x2;
  o.rig.width = 160;
  o.rig.height = 120;
  o.rig.photoWidth = 160;
  o.rig.photoHeight = 120;
  o.noisePreset = preset;
  auto noise = noisePreset(preset);
  EXPECT_TRUE(noise);
  if (noise) o.noise = *noise;
  o.seed = 42;
  return o;
}

std::shared_ptr<const SimBooth> smallBooth(const std::string& preset) {
  static std::mutex mutex;
  static std::map<std::string, std::shared_ptr<const SimBooth>> booths;
  std::lock_guard lock(mutex);
  auto& slot = booths[preset];
  if (!slot) {
    auto booth = SimBooth::create(coarseBody(), smallBoothOptions(preset));
    EXPECT_TRUE(booth) << booth.error().toString();
    if (booth) slot = *booth;
  }
  return slot;
}

}  // namespace station::sim::testing
