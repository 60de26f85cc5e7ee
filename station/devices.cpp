#include "station/devices.h"

#include "drivers/record/replay_source.h"
#include "sim/sim_config.h"

namespace station {

Result<std::unique_ptr<StationDrivers>> makeStationDrivers(const StationConfig& config) {
  auto drivers = std::make_unique<StationDrivers>();
  if (config.config.has("sim")) {
    STATION_ASSIGN_OR_RETURN(sim::SimOptions options,
                             sim::simOptionsFromConfig(config.config, config.baseDir));
    drivers->simBooth = sim::lazyBooth(std::move(options));
    STATION_TRY(sim::registerSimDrivers(drivers->registry, drivers->simBooth));
  }
  STATION_TRY(addReplayDrivers(drivers->registry));
  return drivers;
}

}  // namespace station
