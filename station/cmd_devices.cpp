// `station devices [CONFIG]`: the configured devices and their health (mode check, open, one frame).
#include <iomanip>
#include <ostream>

#include "station/commands.h"
#include "station/devices.h"
#include "station/exit_codes.h"

namespace station {
namespace {

struct DevicesOptions {
  std::string config;
  std::vector<std::string> overrides;
  int timeoutMs = 3000;
};

// Health of one source: validate the configured mode, configure, start, read one frame, stop.
template <class SourceT, class ModeT>
std::string health(SourceT& source, ModeT mode, int timeoutMs, bool& healthy) {
  const ModeCheck check = source.validate(mode);
  if (check.verdict == ModeVerdict::kInvalid) {
    healthy = false;
    return "invalid mode: " + check.reason;
  }
  std::string note = check.verdict == ModeVerdict::kAdjusted ? " (mode adjusted: " + check.reason + ")" : "";
  if (auto c = source.configure(mode); !c) {
    healthy = false;
    return "cannot open: " + c.error().toString();
  }
  if (Status s = source.start(); !s) {
    healthy = false;
    return "cannot start: " + s.error().toString();
  }
  auto frame = source.read(timeoutMs);
  (void)source.stop();
  if (!frame) {
    healthy = false;
    return "no frame: " + frame.error().toString();
  }
  return std::string(frame->status == FrameStatus::kOk ? "ok" : "frame not ok") + note;
}

int runDevices(const DevicesOptions& o, std::ostream& out, std::ostream& err) {
  auto config = loadStationConfigOrDemo(o.config, o.overrides);
  if (!config) {
    err << "station devices: " << config.error().toString() << "\n";
    return exitCodeFor(config.error());
  }
  auto drivers = makeStationDrivers(*config);
  if (!drivers) {
    err << "station devices: " << drivers.error().toString() << "\n";
    return exitCodeFor(drivers.error());
  }
  auto sources = (*drivers)->registry.makeAll(config->config);
  if (!sources) {
    err << "station devices: " << sources.error().toString() << "\n";
    return exitCodeFor(sources.error());
  }
  bool allHealthy = true;
  out << std::left << std::setw(14) << "id" << std::setw(7) << "kind" << std::setw(8) << "driver"
      << std::setw(18) << "model"
      << "health\n";
  const Config& c = config->config;
  for (std::size_t i = 0; i < c.size("capture.devices"); ++i) {
    const Config block = c.item("capture.devices", i);
    const std::string id = block.getString("id");
    bool healthy = true;
    std::string text;
    std::string model;
    for (auto& s : sources->ranges)
      if (s->info().id == id) {
        text = health(*s, rangeModeFromConfig(block), o.timeoutMs, healthy);
        model = s->info().model;
      }
    for (auto& s : sources->photos)
      if (s->info().id == id) {
        text = health(*s, photoModeFromConfig(block), o.timeoutMs, healthy);
        model = s->info().model;
      }
    allHealthy &= healthy;
    out << std::setw(14) << id << std::setw(7) << block.getString("kind") << std::setw(8)
        << block.getString("driver") << std::setw(18) << model << text << "\n";
  }
  if (!allHealthy) {
    err << "station devices: some devices are not healthy (see the health column)\n";
    return kExitDevice;
  }
  return kExitOk;
}

}  // namespace

void addDevicesCommand(CLI::App& app, CommandAction& action) {
  auto o = std::make_shared<DevicesOptions>();
  auto* cmd = app.add_subcommand("devices", "list the configured devices and check each one reads a frame");
  cmd->add_option("config", o->config, "session config (default: the embedded demo)");
  cmd->add_option("--set", o->overrides, "override a key (repeatable)");
  cmd->add_option("--timeout-ms", o->timeoutMs, "read timeout of the health check (default 3000)");
  cmd->callback([o, &action] {
    action = [o](std::ostream& out, std::ostream& err) { return runDevices(*o, out, err); };
  });
}

}  // namespace station
