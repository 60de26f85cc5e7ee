// libFuzzer target: configuration parsing and validation must never crash on any YAML text.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/config.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const station::ConfigSchema schema = [] {
    station::ConfigSchema s;
    s.addInt("sim.seed", 1, 0, 1000000, "", "seed");
    s.addDouble("sim.noise.scale", 1.0, 0.0, 10.0, "", "noise scale");
    s.addEnum("sim.noise.preset", "ideal", {"ideal", "tof"}, "preset");
    s.addString("capture.devices[].driver", "sim", "driver");
    s.addInt("capture.devices[].frames", 1, 1, 100, "", "frames");
    s.add(
        {"capture.devices[].pose", station::ConfigType::kDoubleList, "[0, 0, 0]", -10, 10, {}, "m", "pose"});
    return s;
  }();
  const std::string text(reinterpret_cast<const char*>(data), size);
  auto config = station::Config::parse(text, "fuzz.yaml", schema, {"sim.seed=3"});
  if (config) {
    (void)config->dumpEffective();
    for (std::size_t i = 0; i < config->size("capture.devices"); ++i) {
      (void)config->item("capture.devices", i).getInt("frames");
    }
  }
  return 0;
}
