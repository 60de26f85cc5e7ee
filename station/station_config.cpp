#include "station/station_config.h"

#include "acquisition/capture/capture.h"
#include "core/fs.h"
#include "drivers/api/registry.h"
#include "drivers/record/replay_source.h"
#include "sim/rig.h"
#include "sim/sim_config.h"
#include "sim/sources.h"
#include "station/embedded_config.h"
#include "station/stage_config.h"

namespace station {

namespace fs = std::filesystem;

namespace {

ConfigSchema sessionSchema() {
  ConfigSchema s;
  s.addString("session.label", "", "visitor label stored with the session (shown in lists and the report)");
  s.addString("session.sessions_dir", "sessions",
              "folder of the sessions and their index (relative to the working directory); --sessions wins");
  s.addBool("capture.record", false,
            "also record every device's stream to recordings/<id>.rec (play it back with the replay driver)");
  s.addBool("session.truth", true, "simulated booths: write the ground truth (truth/) and score the fit");
  return s;
}

ConfigSchema buildSchema() {
  ConfigSchema s = driverSchema();
  s.merge(sim::simDriverSchema());
  s.merge(replaySchema());
  s.merge(acquisition::capturePlanSchema());
  s.merge(sim::simConfigSchema());
  s.merge(sessionSchema());
  s.merge(stageSchemas());
  return s;
}

// One device block per rig head and camera of the simulated booth, as a YAML flow sequence.
Result<std::string> simDevices(const Config& config, const fs::path& baseDir, std::size_t& count) {
  STATION_ASSIGN_OR_RETURN(const sim::SimOptions options, sim::simOptionsFromConfig(config, baseDir));
  STATION_ASSIGN_OR_RETURN(const sim::Rig rig, sim::makeRig(options.rig));
  std::string yaml = "[";
  auto add = [&](const std::string& block) {
    if (count++) yaml += ", ";
    yaml += block;
  };
  for (const sim::RangeHead& h : rig.heads) {
    add("{id: " + h.name + ", driver: sim, kind: range, width: " + std::to_string(h.camera.width) +
        ", height: " + std::to_string(h.camera.height) + ", minRangeM: " + std::to_string(h.minRangeMetres) +
        ", maxRangeM: " + std::to_string(h.maxRangeMetres) + "}");
  }
  const std::int64_t plates = config.getInt("capture.plate_frames");
  for (const sim::PhotoCamera& p : rig.photos) {
    add("{id: " + p.name + ", driver: sim, kind: photo, width: " + std::to_string(p.camera.width) +
        ", height: " + std::to_string(p.camera.height) + ", sim: {plate_frames: " + std::to_string(plates) +
        "}}");
  }
  return yaml + "]";
}

}  // namespace

const ConfigSchema& stationSchema() {
  static const ConfigSchema schema = buildSchema();
  return schema;
}

Result<StationConfig> parseStationConfig(const std::string& text, const std::string& name,
                                         const fs::path& baseDir, const std::vector<std::string>& overrides) {
  STATION_ASSIGN_OR_RETURN(Config config, Config::parse(text, name, stationSchema(), overrides));
  StationConfig out{std::move(config), {}, baseDir, {}};
  if (out.config.size("capture.devices") == 0 && out.config.has("sim")) {
    std::size_t count = 0;
    STATION_ASSIGN_OR_RETURN(const std::string devices, simDevices(out.config, baseDir, count));
    std::vector<std::string> withDevices = overrides;
    withDevices.push_back("capture.devices=" + devices);
    STATION_ASSIGN_OR_RETURN(out.config, Config::parse(text, name, stationSchema(), withDevices));
    out.notes.push_back("capture.devices: " + std::to_string(count) +
                        " simulated devices, one per rig head and camera of sim.rig");
  }
  return out;
}

Result<StationConfig> loadStationConfig(const fs::path& path, const std::vector<std::string>& overrides) {
  auto text = readFile(path);
  if (!text) {
    return Error(ErrorCode::kNotFound, "cannot read config " + path.string() + ": " +
                                           text.error().toString() + " (the examples are in config/)");
  }
  STATION_ASSIGN_OR_RETURN(StationConfig out,
                           parseStationConfig(*text, path.string(), path.parent_path(), overrides));
  out.path = path;
  return out;
}

Result<StationConfig> loadStationConfigOrDemo(const fs::path& path,
                                              const std::vector<std::string>& overrides) {
  if (!path.empty()) return loadStationConfig(path, overrides);
  return parseStationConfig(embeddedDemoConfig(), "demo.yaml (embedded)", ".", overrides);
}

}  // namespace station
