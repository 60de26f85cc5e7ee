// `station sim-preview --config FILE --out DIR`: renders one simulated booth capture as PNGs plus ground
// truth.
#include <ostream>

#include "core/config.h"
#include "sim/preview.h"
#include "sim/sim_config.h"
#include "station/commands.h"
#include "station/exit_codes.h"

namespace station {
namespace {

struct SimPreviewOptions {
  std::string config;
  std::string out;
  std::vector<std::string> overrides;
};

int runSimPreview(const SimPreviewOptions& options, std::ostream& out, std::ostream& err) {
  const ConfigSchema schema = sim::simConfigSchema();
  auto config = Config::load(options.config, schema, options.overrides);
  if (!config) {
    err << "station sim-preview: " << config.error().toString() << "\n";
    return exitCodeFor(config.error());
  }
  const std::filesystem::path base = std::filesystem::path(options.config).parent_path();
  auto summary = sim::writeSimPreview(*config, base, options.out);
  if (!summary) {
    err << "station sim-preview: " << summary.error().toString() << "\n";
    return exitCodeFor(summary.error());
  }
  out << "wrote " << summary->depthFrames << " depth frames and " << summary->photos << " photos to "
      << options.out << " (" << static_cast<int>(100.0 * summary->holeFraction + 0.5)
      << "% of ideal returns lost to degradation)\n";
  return kExitOk;
}

}  // namespace

void addSimPreviewCommand(CLI::App& app, CommandAction& action) {
  auto options = std::make_shared<SimPreviewOptions>();
  auto* cmd = app.add_subcommand(
      "sim-preview", "render a simulated booth capture (false-colour depth, photos, plates, truth) as PNGs");
  cmd->add_option("--config", options->config, "YAML file with a sim: section (see config/sim-preview.yaml)")
      ->required();
  cmd->add_option("--out", options->out, "output folder (created)")->required();
  cmd->add_option("--set", options->overrides, "override a key: sim.seed=7 (repeatable)");
  cmd->callback([options, &action] {
    action = [options](std::ostream& out, std::ostream& err) { return runSimPreview(*options, out, err); };
  });
}

}  // namespace station
