// `station validate CONFIG`: every problem of a config at once, without touching any device.
#include <algorithm>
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
  std::vector<std::string> problems;
  for (std::size_t i = 0; i < config->config.size("capture.devices"); ++i) {
    const Config block = config->config.item("capture.devices", i);
    const std::string driver = block.getString("driver");
    const auto& names = block.getString("kind") == "range" ? (*drivers)->registry.rangeDrivers()
                                                           : (*drivers)->registry.photoDrivers();
    if (std::find(names.begin(), names.end(), driver) != names.end()) continue;
    std::string p = "capture.devices[" + std::to_string(i) + "].driver: no " + block.getString("kind") +
                    " driver '" + driver + "' in this build (have:";
    for (const std::string& n : names)
      p += " " + n;
    problems.push_back(p + ")");
  }
  if (!problems.empty()) {
    err << "station validate: " << o.config << ": " << problems.size() << " problem(s):\n";
    for (const std::string& p : problems)
      err << "  " << p << "\n";
    return kExitBadInput;
  }
  out << o.config << ": valid (" << config->config.size("capture.devices") << " devices)\n";
  for (const std::string& n : config->notes)
    out << "  " << n << "\n";
  if (o.effective) out << config->config.dumpEffective();
  return kExitOk;
}

}  // namespace

void addConfigKeysCommand(CLI::App& app, CommandAction& action) {
  auto* cmd = app.add_subcommand("config-keys",
                                 "print every config key (type, default, range, unit, meaning) as "
                                 "a Markdown table (config/README.md holds it)");
  cmd->callback([&action] {
    action = [](std::ostream& out, std::ostream&) {
      out << stationSchema().markdown();
      return kExitOk;
    };
  });
}

void addValidateCommand(CLI::App& app, CommandAction& action) {
  auto o = std::make_shared<ValidateOptions>();
  auto* cmd = app.add_subcommand("validate", "check a config and list every problem at once");
  cmd->add_option("config", o->config, "session config (YAML)")->required();
  cmd->add_option("--set", o->overrides, "override a key (repeatable)");
  cmd->add_flag("--effective", o->effective, "also print the config with every default filled in");
  cmd->callback([o, &action] {
    action = [o](std::ostream& out, std::ostream& err) { return runValidate(*o, out, err); };
  });
}

}  // namespace station
