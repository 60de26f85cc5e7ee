#pragma once
// Logging: one spdlog logger per module sharing one sink; level from options or STATION_LOG; optional JSON
// lines.

#include <spdlog/spdlog.h>

#include <memory>
#include <string>
#include <string_view>

#include "core/result.h"

namespace station {

struct LogOptions {
  std::string level;  // trace|debug|info|warn|error|critical|off; empty = $STATION_LOG, else "info"
  bool json = false;  // one JSON object per line instead of text
  std::string file;   // also append to this file when not empty
};

// Configures the shared sink and level of every module logger (existing and future). Call once at start;
// calling again reconfigures. Errors: unknown level name, unwritable file.
Status setupLogging(const LogOptions& options);

// The logger of one module ("core", "meshio", "sim", ...), created on first use with the shared sinks.
std::shared_ptr<spdlog::logger> logger(std::string_view module);

// JSON string escaping used by the JSON-lines sink (also handy for small JSON writers).
std::string jsonEscape(std::string_view text);

}  // namespace station
