#pragma once
// The drivers the station program knows (the only place that names concrete drivers), and building the
// configured devices through them.

#include <memory>

#include "core/result.h"
#include "drivers/api/registry.h"
#include "sim/sources.h"
#include "station/station_config.h"

namespace station {

// A registry with every driver of this build: sim (when the config has a sim section) and replay.
struct StationDrivers {
  DriverRegistry registry;
  sim::SimBoothProvider simBooth;  // empty when the config has no sim section
};
Result<std::unique_ptr<StationDrivers>> makeStationDrivers(const StationConfig& config);

}  // namespace station
