#pragma once
// The station's configuration: one schema made of every module's keys (devices, sim, capture plan,
// fusion, fitting, export, report, session), loading with --set overrides, and the simulated booth's
// device list filled in when a config has a `sim` section but lists no devices.

#include <filesystem>
#include <string>
#include <vector>

#include "core/config.h"
#include "core/result.h"

namespace station {

// Every key the station understands (config/README.md documents exactly these).
const ConfigSchema& stationSchema();

// A loaded config and where it came from.
struct StationConfig {
  Config config;
  std::filesystem::path path;      // the file it was read from ("" for the embedded demo)
  std::filesystem::path baseDir;   // relative paths in it are taken from here
  std::vector<std::string> notes;  // what was filled in (e.g. "12 sim devices from the rig")
};

// Loads and validates a config file (every problem at once). When capture.devices is empty and the config
// has a sim section, one sim device per rig head and camera is added (ids = rig names).
Result<StationConfig> loadStationConfig(const std::filesystem::path& path,
                                        const std::vector<std::string>& overrides = {});
// The same from YAML text (name is used in messages; baseDir for relative paths).
Result<StationConfig> parseStationConfig(const std::string& text, const std::string& name,
                                         const std::filesystem::path& baseDir,
                                         const std::vector<std::string>& overrides = {});

// loadStationConfig, or the embedded demo config (config/demo.yaml) when path is empty.
Result<StationConfig> loadStationConfigOrDemo(const std::filesystem::path& path,
                                              const std::vector<std::string>& overrides = {});

}  // namespace station
