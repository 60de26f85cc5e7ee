// `station sessions list|show|export|delete`: the stored sessions.
#include <ctime>
#include <iomanip>
#include <ostream>
#include <system_error>

#include "core/fs.h"
#include "station/commands.h"
#include "station/exit_codes.h"
#include "station/session_command.h"
#include "station/session_layout.h"

namespace station {
namespace {

namespace fs = std::filesystem;
using acquisition::SessionRecord;

struct SessionsOptions {
  std::string sessions;
  std::string id;
  std::string out;
  bool json = false;
  bool yes = false;
};

std::string when(std::int64_t ns) {
  const std::time_t t = static_cast<std::time_t>(ns / 1'000'000'000);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%d %H:%M:%S", &tm);
  return text;
}

std::string stateText(const SessionRecord& r) {
  std::string s = acquisition::sessionStateName(r.state);
  if (r.state == acquisition::SessionState::kFailed)
    s += std::string(" after ") + acquisition::sessionStateName(r.failedAt);
  return s;
}

int fail(const std::string& verb, const Error& e, std::ostream& err) {
  err << "station sessions " << verb << ": " << e.toString() << "\n";
  return exitCodeFor(e);
}

int list(const SessionsOptions& o, std::ostream& out, std::ostream& err) {
  auto store = openSessionStore(o.sessions);
  if (!store) return fail("list", store.error(), err);
  auto all = store->list();
  if (!all) return fail("list", all.error(), err);
  if (all->empty()) {
    out << "no sessions in " << store->root().string() << "\n";
    return kExitOk;
  }
  out << std::left << std::setw(22) << "id" << std::setw(21) << "created (UTC)" << std::setw(26) << "state"
      << "label\n";
  for (const SessionRecord& r : *all)
    out << std::setw(22) << r.id << std::setw(21) << when(r.createdNs) << std::setw(26) << stateText(r)
        << r.label << "\n";
  return kExitOk;
}

int show(const SessionsOptions& o, std::ostream& out, std::ostream& err) {
  auto store = openSessionStore(o.sessions);
  if (!store) return fail("show", store.error(), err);
  auto r = store->get(o.id);
  if (!r) return fail("show", r.error(), err);
  out << "session  " << r->id << "\nlabel    " << r->label << "\nstate    " << stateText(*r) << "\n";
  if (!r->reason.empty()) out << "reason   " << r->reason << "\n";
  out << "created  " << when(r->createdNs) << " UTC\nupdated  " << when(r->updatedNs) << " UTC\nconfig   "
      << r->configName << "\nfolder   " << r->dir.string() << "\n";
  for (const acquisition::StageTiming& t : r->stages)
    out << "stage    " << std::left << std::setw(8) << t.stage << std::fixed << std::setprecision(2)
        << t.seconds << " s, peak " << (t.peakRssBytes >> 20) << " MiB\n";
  const SessionLayout layout{r->dir};
  if (fs::exists(layout.reportHtml())) out << "report   " << layout.reportHtml().string() << "\n";
  return kExitOk;
}

int exportSession(const SessionsOptions& o, std::ostream& out, std::ostream& err) {
  auto store = openSessionStore(o.sessions);
  if (!store) return fail("export", store.error(), err);
  auto r = store->get(o.id);
  if (!r) return fail("export", r.error(), err);
  if (r->state != acquisition::SessionState::kExported) {
    return fail(
        "export",
        Error(ErrorCode::kFailedPrecondition, "session " + o.id + " is " + stateText(*r) +
                                                  ": nothing exported yet (`station resume " + o.id + "`)"),
        err);
  }
  const SessionLayout layout{r->dir};
  const fs::path dest(o.out);
  std::error_code ec;
  fs::create_directories(dest, ec);
  if (ec)
    return fail("export", Error(ErrorCode::kIo, "cannot create " + dest.string() + ": " + ec.message()), err);
  std::size_t copied = 0;
  auto copy = [&](const fs::path& from, const fs::path& to) -> Status {
    if (!fs::exists(from)) return {};
    STATION_ASSIGN_OR_RETURN(const std::string bytes, readFile(from));
    ++copied;
    return writeFileAtomic(to, bytes);
  };
  for (const char* name :
       {"avatar.wrl", "avatar.x3d", "avatar.glb", "avatar.png", "avatar_capture.ply", "features.json"}) {
    if (Status s = copy(layout.body() / name, dest / name); !s) return fail("export", s.error(), err);
  }
  for (const fs::path& f : {layout.report(), layout.reportHtml(), layout.scan()}) {
    if (Status s = copy(f, dest / f.filename()); !s) return fail("export", s.error(), err);
  }
  out << "copied " << copied << " files of session " << o.id << " to " << dest.string() << "\n";
  return kExitOk;
}

int remove(const SessionsOptions& o, std::ostream& out, std::ostream& err) {
  if (!o.yes) {
    err << "station sessions delete: this removes every file and index row of session " << o.id
        << "; add --yes to confirm\n";
    return kExitUsage;
  }
  auto store = openSessionStore(o.sessions);
  if (!store) return fail("delete", store.error(), err);
  if (Status s = store->remove(o.id); !s) return fail("delete", s.error(), err);
  out << "deleted session " << o.id << " (files and index rows)\n";
  return kExitOk;
}

}  // namespace

void addSessionsCommand(CLI::App& app, CommandAction& action) {
  auto o = std::make_shared<SessionsOptions>();
  auto* cmd = app.add_subcommand("sessions", "list, show, export or delete stored sessions");
  cmd->require_subcommand(1);
  cmd->fallthrough();  // --sessions may also follow the subcommand
  cmd->add_option("--sessions", o->sessions, "sessions folder (default \"sessions\")");
  auto* l = cmd->add_subcommand("list", "every session, newest first");
  l->callback(
      [o, &action] { action = [o](std::ostream& out, std::ostream& err) { return list(*o, out, err); }; });
  auto* s = cmd->add_subcommand("show", "one session: state, timings, folder, report");
  s->add_option("id", o->id, "session id")->required();
  s->callback(
      [o, &action] { action = [o](std::ostream& out, std::ostream& err) { return show(*o, out, err); }; });
  auto* e = cmd->add_subcommand("export", "copy a session's avatar files and report to a folder");
  e->add_option("id", o->id, "session id")->required();
  e->add_option("--out", o->out, "destination folder (created)")->required();
  e->callback([o, &action] {
    action = [o](std::ostream& out, std::ostream& err) { return exportSession(*o, out, err); };
  });
  auto* d = cmd->add_subcommand("delete", "remove every trace of a session (files and index rows)");
  d->add_option("id", o->id, "session id")->required();
  d->add_flag("--yes", o->yes, "confirm");
  d->callback(
      [o, &action] { action = [o](std::ostream& out, std::ostream& err) { return remove(*o, out, err); }; });
}

}  // namespace station
