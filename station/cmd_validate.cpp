// `station validate CONFIG`: every problem of a config at once, without touching any device.
#include <ostream>

#include "sim/sim_config.h"
#include "station/commands.h"
#include "station/devices.h"
#include "station/exit_codes.h"

namespace station {
namespace {

struct ValidateOptions {
  std::string config;
  std::vector<std::string> overrides;
  bool effective = false;
};

int runValidate(const ValidateOptions& o, std::ostream& out, std::ostream& err) {
  auto config = loadStationConfig(o.config, o.overrides);
  if (!config) {
    err << "station validate: " << config.error().toString() << "\n";
    return exitCodeFor(config.error());
  }
  // Checks that need more than the schema: the simulated body and rig, the device blocks' drivers.
  auto drivers = makeStationDrivers(*config);
  if (!drivers) {
    err << "station validate: " << o.config << ": " << drivers.error().toString() << "\n";
    return exitCodeFor(drivers.error());
  }
  for (std::size_t i = 0; i < config->config.size("capture.devices"); ++i) {
    const Config block = config->config.item("capture.devices", i);
    const std::string driver = block.getString("driver");
    const auto& names = block.getString("kind") == "range" ? (*drivers)->registry.rangeDrivers()
                                                           : (*drivers)->registry.photoDrivers();
    if (std::find(names.begin(), names.end(), driver) == names.end()) {
      err << "station validate: " << o.config << ": capture.devices[" << i << "].driver: no "
          << block.getString("kind") << " driver '" << driver << "' in this build (have:";
      for (const std::string& n : names) err << " " << n;
      err << ")\n";
      return kExitBadInput;
    }
  }
  out << o.config << ": valid (" << config->config.size("capture.devices") << " devices)\n";
  for (const std::string& n : config->notes) out << "  " << n << "\n";
  if (o.effective) out << config->config.dumpEffective();
  return kExitOk;
}

}  // namespace

void addValidateCommand(CLI::App& app, CommandAction& action) {
  auto o = std::make_shared<ValidateOptions>();
  auto* cmd = app.add_subcommand("validate", "check a config and list every problem at once");
  cmd->add_option("config", o->config, "session config (YAML)")->required();
  cmd->add_option("--set", o->overrides, "override a key (repeatable)");
  cmd->add_flag("--effective", o->effective, "also print the config with every default filled in");
  cmd->callback([o, &action] { action = [o](std::ostream& out, std::ostream& err) { return runValidate(*o, out, err); }; });
}

}  // namespace station
