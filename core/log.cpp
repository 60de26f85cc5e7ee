#include "core/log.h"

#include <spdlog/pattern_formatter.h>
#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>

#include <cstdlib>
#include <mutex>
#include <vector>

namespace station {
namespace {

// Formatter flag %* : the message as a JSON string body (escaped, no quotes).
class JsonMessageFlag : public spdlog::custom_flag_formatter {
 public:
  void format(const spdlog::details::log_msg& msg, const std::tm&, spdlog::memory_buf_t& dest) override {
    const std::string escaped = jsonEscape(std::string_view(msg.payload.data(), msg.payload.size()));
    dest.append(escaped.data(), escaped.data() + escaped.size());
  }
  std::unique_ptr<custom_flag_formatter> clone() const override {
    return std::make_unique<JsonMessageFlag>();
  }
};

struct LogState {
  std::mutex mutex;
  std::vector<spdlog::sink_ptr> sinks;
  spdlog::level::level_enum level = spdlog::level::info;
  bool json = false;
};

LogState& state() {
  static LogState s;
  return s;
}

std::unique_ptr<spdlog::formatter> makeFormatter(bool json) {
  auto formatter = std::make_unique<spdlog::pattern_formatter>();
  if (json) {
    formatter->add_flag<JsonMessageFlag>('*').set_pattern(
        R"({"time":"%Y-%m-%dT%H:%M:%S.%e%z","level":"%l","module":"%n","thread":%t,"msg":"%*"})");
  } else {
    formatter->set_pattern("%H:%M:%S.%e %^%-5l%$ [%n] %v");
  }
  return formatter;
}

void applyTo(spdlog::logger& logger, const LogState& s) {
  logger.sinks() = s.sinks;
  logger.set_level(s.level);
  logger.set_formatter(makeFormatter(s.json));
  logger.flush_on(spdlog::level::warn);
}

}  // namespace

std::string jsonEscape(std::string_view text) {
  std::string out;
  out.reserve(text.size() + 8);
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (c < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += ch;
        }
    }
  }
  return out;
}

Status setupLogging(const LogOptions& options) {
  std::string levelName = options.level;
  if (levelName.empty()) {
    const char* env = std::getenv("STATION_LOG");
    levelName = env && *env ? env : "info";
  }
  const auto level = spdlog::level::from_str(levelName);
  if (level == spdlog::level::off && levelName != "off") {
    return Error(ErrorCode::kInvalidArgument, "unknown log level '" + levelName +
                                                  "'; use trace, debug, info, warn, error, critical or off");
  }
  std::vector<spdlog::sink_ptr> sinks{std::make_shared<spdlog::sinks::stderr_color_sink_mt>()};
  if (!options.file.empty()) {
    try {
      sinks.push_back(std::make_shared<spdlog::sinks::basic_file_sink_mt>(options.file));
    } catch (const spdlog::spdlog_ex& e) {
      return Error(ErrorCode::kIo, "cannot open log file " + options.file + ": " + e.what());
    }
  }
  LogState& s = state();
  std::lock_guard lock(s.mutex);
  s.sinks = std::move(sinks);
  s.level = level;
  s.json = options.json;
  spdlog::apply_all([&](const std::shared_ptr<spdlog::logger>& l) { applyTo(*l, s); });
  return ok();
}

std::shared_ptr<spdlog::logger> logger(std::string_view module) {
  LogState& s = state();
  std::lock_guard lock(s.mutex);
  const std::string name(module);
  if (auto existing = spdlog::get(name)) return existing;
  if (s.sinks.empty()) s.sinks.push_back(std::make_shared<spdlog::sinks::stderr_color_sink_mt>());
  auto created = std::make_shared<spdlog::logger>(name, s.sinks.begin(), s.sinks.end());
  applyTo(*created, s);
  spdlog::register_logger(created);
  return created;
}

}  // namespace station
