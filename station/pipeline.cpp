#include "station/pipeline.h"

#include <chrono>

#include "core/fs.h"
#include "core/log.h"

namespace station {

namespace fs = std::filesystem;
using acquisition::SessionRecord;
using acquisition::SessionState;
using acquisition::SessionStore;
using nlohmann::json;

void StageContext::warn(const std::string& stage, const std::string& message) const {
  if (warnings) warnings->push_back(stage + ": " + message);
  progress.event({"warning", stage, "", 0, 0, message});
}

void StageContext::note(const std::string& stage, const std::string& message) const {
  progress.event({"info", stage, "", 0, 0, message});
}

namespace {

struct StageDef {
  const char* name;
  SessionState before;  // state the session must have reached for this stage to run
  SessionState during;  // state while it runs (capturing for capture, else unchanged)
  SessionState after;   // state once it is done
  StageFunction run;
};

constexpr StageDef kStages[] = {
    {"capture", SessionState::kCreated, SessionState::kCapturing, SessionState::kCaptured, runCaptureStage},
    {"fuse", SessionState::kCaptured, SessionState::kCaptured, SessionState::kFused, runFuseStage},
    {"fit", SessionState::kFused, SessionState::kFused, SessionState::kFitted, runFitStage},
    {"export", SessionState::kFitted, SessionState::kFitted, SessionState::kExported, runExportStage},
};

// The last good state of a session (failed sessions continue from where they failed).
SessionState reached(const SessionRecord& r) {
  SessionState s = r.state == SessionState::kFailed ? r.failedAt : r.state;
  return s == SessionState::kCapturing ? SessionState::kCreated : s;
}

Result<SessionRun> runStages(SessionStore& store, const std::string& id, const StationConfig& config,
                             Progress& progress, const std::atomic<bool>* cancel) {
  STATION_ASSIGN_OR_RETURN(SessionRecord record, store.get(id));
  SessionRun run;
  StageContext context{config, SessionLayout{record.dir}, id, progress, cancel, &run.warnings};
  SessionState state = reached(record);
  for (const StageDef& stage : kStages) {
    if (state > stage.before) continue;  // already done
    if (cancel && cancel->load())
      return Error(ErrorCode::kCancelled, "session " + id + " stopped on request");
    if (stage.during != state) STATION_TRY(store.setState(id, stage.during));
    progress.event({"stage-start", stage.name, "", 0, 0, ""});
    const auto start = std::chrono::steady_clock::now();
    const std::size_t warnedBefore = run.warnings.size();
    auto summary = stage.run(context);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (!summary) {
      const Error e = summary.error().withContext(std::string(stage.name) + " stage");
      progress.event({"error", stage.name, "", 0, 0, e.toString()});
      if (e.code() != ErrorCode::kCancelled) (void)store.fail(id, e.toString());
      return e;
    }
    // What the stage warned about goes into its summary (the report lists it), unless it wrote its own list.
    if (!summary->contains("warnings")) {
      const std::string prefix = std::string(stage.name) + ": ";
      json issued = json::array();
      for (std::size_t w = warnedBefore; w < run.warnings.size(); ++w) {
        const std::string& text = run.warnings[w];
        issued.push_back(text.rfind(prefix, 0) == 0 ? text.substr(prefix.size()) : text);
      }
      (*summary)["warnings"] = issued;
    }
    const std::int64_t rss = acquisition::peakRssBytes();
    (*summary)["seconds"] = seconds;
    (*summary)["peak_rss_bytes"] = rss;
    STATION_TRY(writeFileAtomic(context.layout.stage(stage.name), summary->dump(2) + "\n"));
    STATION_TRY(store.recordStage(id, {stage.name, seconds, rss}));
    STATION_TRY(store.setState(id, stage.after));
    state = stage.after;
    progress.event({"stage-end", stage.name, "", 1, 1, summary->value("message", std::string("done"))});
  }
  STATION_ASSIGN_OR_RETURN(run.record, store.get(id));
  return run;
}

}  // namespace

Result<StationConfig> sessionConfig(const SessionLayout& layout) {
  STATION_ASSIGN_OR_RETURN(const std::string origin, readFile(layout.origin()));
  fs::path base;
  try {
    base = json::parse(origin).at("base_dir").get<std::string>();
  } catch (const std::exception& e) {
    return Error(ErrorCode::kParse, layout.origin().string() + ": " + e.what());
  }
  STATION_ASSIGN_OR_RETURN(const std::string text, readFile(layout.config()));
  return parseStationConfig(text, layout.config().string(), base);
}

Result<SessionRun> runNewSession(const StationConfig& config, SessionStore& store, Progress& progress,
                                 const std::string& label, const std::atomic<bool>* cancel) {
  const std::string name = config.path.empty() ? std::string("(embedded demo)") : config.path.string();
  STATION_ASSIGN_OR_RETURN(const SessionRecord record, store.create(label, name));
  const SessionLayout layout{record.dir};
  STATION_TRY(writeFileAtomic(layout.config(), "# The config as run by station " STATION_VERSION
                                               ", every default filled in.\n" +
                                                   config.config.dumpEffective()));
  const json origin = {
      {"config", name},
      {"base_dir", fs::absolute(config.baseDir.empty() ? fs::path(".") : config.baseDir).string()},
      {"station_version", STATION_VERSION},
      {"notes", config.notes}};
  STATION_TRY(writeFileAtomic(layout.origin(), origin.dump(2) + "\n"));
  progress.event({"session", "", "", 0, 0, "session " + record.id + " in " + record.dir.string()});
  return runStages(store, record.id, config, progress, cancel);
}

Result<SessionRun> resumeSession(SessionStore& store, const std::string& id, Progress& progress,
                                 const std::atomic<bool>* cancel) {
  STATION_ASSIGN_OR_RETURN(const SessionRecord record, store.get(id));
  if (record.state == SessionState::kExported) {
    SessionRun run;
    run.record = record;
    progress.event({"session", "", "", 0, 0, "session " + id + " is already complete; nothing to resume"});
    return run;
  }
  STATION_ASSIGN_OR_RETURN(const StationConfig config, sessionConfig(SessionLayout{record.dir}));
  progress.event(
      {"session", "", "", 0, 0,
       "resuming session " + id + " after stage state '" + sessionStateName(reached(record)) + "'"});
  return runStages(store, id, config, progress, cancel);
}

Result<SessionRun> refitSession(SessionStore& store, const std::string& id, Progress& progress,
                                const std::atomic<bool>* cancel) {
  STATION_ASSIGN_OR_RETURN(const SessionRecord record, store.get(id));
  if (reached(record) < SessionState::kFused) {
    return Error(ErrorCode::kFailedPrecondition, "session " + id + " has not been fused yet (state " +
                                                     sessionStateName(reached(record)) +
                                                     "): run `station resume " + id + "` first");
  }
  STATION_ASSIGN_OR_RETURN(const StationConfig config, sessionConfig(SessionLayout{record.dir}));
  STATION_TRY(store.setState(id, SessionState::kFused));
  return runStages(store, id, config, progress, cancel);
}

}  // namespace station
