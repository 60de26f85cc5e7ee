#pragma once
// The `sim` config section: schema, and SimOptions from a validated Config.

#include <filesystem>

#include "core/config.h"
#include "core/result.h"
#include "sim/booth.h"

namespace station::sim {

// Every key of the `sim` section (body, rig, noise, seed) with defaults, ranges and one-line docs.
ConfigSchema simConfigSchema();

// SimOptions from a config validated against a schema that includes simConfigSchema(). Relative paths are
// taken from baseDir (the config file's folder). Errors name the key that is wrong.
Result<SimOptions> simOptionsFromConfig(const Config& config, const std::filesystem::path& baseDir);

}  // namespace station::sim
