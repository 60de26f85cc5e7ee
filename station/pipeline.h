#pragma once
// A session's stages in order — capture, fuse, fit, export (with the report) — each writing its files
// atomically and then moving the session's index state forward, so a session stopped at any instant
// continues from the last finished stage with `station resume`.

#include <atomic>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "acquisition/store/session_store.h"
#include "core/result.h"
#include "station/progress.h"
#include "station/session_layout.h"
#include "station/station_config.h"

namespace station {

// What every stage gets.
struct StageContext {
  const StationConfig& config;
  SessionLayout layout;
  std::string sessionId;
  Progress& progress;
  const std::atomic<bool>* cancel = nullptr;
  std::vector<std::string>* warnings = nullptr;  // appended by stages; also in their summaries

  void warn(const std::string& stage, const std::string& message) const;
  void note(const std::string& stage, const std::string& message) const;
};

// One stage: runs from what earlier stages left on disk and returns its summary (stages/<name>.json).
using StageFunction = Result<nlohmann::json> (*)(const StageContext& context);

// The stage functions (stage_*.cpp).
Result<nlohmann::json> runCaptureStage(const StageContext& context);
Result<nlohmann::json> runFuseStage(const StageContext& context);
Result<nlohmann::json> runFitStage(const StageContext& context);
Result<nlohmann::json> runExportStage(const StageContext& context);

// How a run ended.
struct SessionRun {
  acquisition::SessionRecord record;  // the index row afterwards
  std::vector<std::string> warnings;
};

// Creates a session for this config (session.yaml = the config as run) and runs every stage.
Result<SessionRun> runNewSession(const StationConfig& config, acquisition::SessionStore& store,
                                 Progress& progress, const std::string& label,
                                 const std::atomic<bool>* cancel = nullptr);
// Continues a session from its last finished stage (the config as run is read back from session.yaml).
Result<SessionRun> resumeSession(acquisition::SessionStore& store, const std::string& id, Progress& progress,
                                 const std::atomic<bool>* cancel = nullptr);
// Re-runs fitting and export from what is on disk (raw frames, scan, an edited body/features.json).
Result<SessionRun> refitSession(acquisition::SessionStore& store, const std::string& id, Progress& progress,
                                const std::atomic<bool>* cancel = nullptr);
// The config a session was run with (session.yaml + the base folder of its relative paths).
Result<StationConfig> sessionConfig(const SessionLayout& layout);

}  // namespace station
