// `station run [CONFIG]`, `station resume ID`, `station fit ID`: whole sessions, resumable.
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <iostream>
#include <ostream>

#include "station/commands.h"
#include "station/exit_codes.h"
#include "station/pipeline.h"
#include "station/session_command.h"

namespace station {
namespace {

std::atomic<bool> gCancel{false};
extern "C" void onInterrupt(int) {
  gCancel.store(true);
}

struct RunOptions {
  std::string config;  // empty = the embedded demo config
  std::vector<std::string> overrides;
  std::string sessions;
  std::string label;
  std::string events = "auto";
  std::string id;
};

// Prints where the results are.
void printOutcome(const SessionRun& run, std::ostream& out) {
  const SessionLayout layout{run.record.dir};
  out << "session " << run.record.id << ": " << acquisition::sessionStateName(run.record.state) << "\n";
  if (run.record.state == acquisition::SessionState::kExported) {
    out << "  avatar:  " << (layout.body() / "avatar.x3d").string() << " (also avatar.wrl, avatar.glb)\n";
    out << "  report:  " << layout.reportHtml().string() << "\n";
    out << "  viewer:  " << (layout.dir / "viewer.html").string() << "\n";
  }
  if (!run.warnings.empty()) out << "  " << run.warnings.size() << " warning(s): see the report\n";
}

int finish(const Result<SessionRun>& run, const std::string& verb, std::ostream& out, std::ostream& err) {
  if (!run) {
    err << "station " << verb << ": " << run.error().toString() << "\n";
    if (run.error().code() != ErrorCode::kNotFound && run.error().code() != ErrorCode::kInvalidArgument)
      err << "(what was captured is kept; `station resume ID` continues from the last finished stage)\n";
    return exitCodeFor(run.error());
  }
  printOutcome(*run, out);
  return kExitOk;
}

ProgressMode progressMode(const std::string& text) {
  ProgressMode mode = ProgressMode::kAuto;
  parseProgressMode(text, mode);
  return mode;
}

int runRun(const RunOptions& o, std::ostream& out, std::ostream& err) {
  auto config = loadStationConfigOrDemo(o.config, o.overrides);
  if (!config) {
    err << "station run: " << config.error().toString() << "\n";
    return exitCodeFor(config.error());
  }
  const std::string sessions =
      o.sessions.empty() ? config->config.getString("session.sessions_dir") : o.sessions;
  auto store = acquisition::SessionStore::open(sessions);
  if (!store) {
    err << "station run: " << store.error().toString() << "\n";
    return exitCodeFor(store.error());
  }
  Progress progress(err, progressMode(o.events), isatty(STDERR_FILENO) != 0);
  const std::string label = o.label.empty() ? config->config.getString("session.label") : o.label;
  std::signal(SIGINT, onInterrupt);
  std::signal(SIGTERM, onInterrupt);
  return finish(runNewSession(*config, *store, progress, label, &gCancel), "run", out, err);
}

template <class Fn>
int runOnSession(const RunOptions& o, const std::string& verb, Fn fn, std::ostream& out, std::ostream& err) {
  auto store = openSessionStore(o.sessions);
  if (!store) {
    err << "station " << verb << ": " << store.error().toString() << "\n";
    return exitCodeFor(store.error());
  }
  Progress progress(err, progressMode(o.events), isatty(STDERR_FILENO) != 0);
  std::signal(SIGINT, onInterrupt);
  std::signal(SIGTERM, onInterrupt);
  return finish(fn(*store, o.id, progress, &gCancel), verb, out, err);
}

void addCommon(CLI::App* cmd, RunOptions& o) {
  cmd->add_option("--sessions", o.sessions, "sessions folder (default: session.sessions_dir, \"sessions\")");
  cmd->add_option("--events", o.events, "progress output: auto|bar|plain|json|quiet (default auto)");
}

}  // namespace

void addRunCommands(CLI::App& app, CommandAction& action) {
  auto run = std::make_shared<RunOptions>();
  auto* r =
      app.add_subcommand("run", "run one whole session: capture, fuse, photo-clone, refine, export, report");
  r->add_option("config", run->config,
                "session config (YAML); default: the embedded demo (config/demo.yaml)");
  r->add_option("--set", run->overrides, "override a key: capture.frames_per_head=3 (repeatable)");
  r->add_option("--label", run->label, "visitor label stored with the session");
  addCommon(r, *run);
  r->callback(
      [run, &action] { action = [run](std::ostream& o, std::ostream& e) { return runRun(*run, o, e); }; });

  auto resume = std::make_shared<RunOptions>();
  auto* s = app.add_subcommand("resume", "continue a session from its last finished stage");
  s->add_option("id", resume->id, "session id (`station sessions list`)")->required();
  addCommon(s, *resume);
  s->callback([resume, &action] {
    action = [resume](std::ostream& o, std::ostream& e) {
      return runOnSession(*resume, "resume", resumeSession, o, e);
    };
  });

  auto fit = std::make_shared<RunOptions>();
  auto* f = app.add_subcommand("fit",
                               "re-run fitting and export from what is on disk (e.g. after editing "
                               "body/features.json)");
  f->add_option("id", fit->id, "session id")->required();
  addCommon(f, *fit);
  f->callback([fit, &action] {
    action = [fit](std::ostream& o, std::ostream& e) {
      return runOnSession(*fit, "fit", refitSession, o, e);
    };
  });
}

}  // namespace station
