#include "acquisition/store/session_store.h"

#include <sqlite3.h>
#include <sys/resource.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <random>
#include <system_error>

namespace station::acquisition {

namespace fs = std::filesystem;

namespace {

constexpr std::array<const char*, 7> kStateNames = {"created", "capturing", "captured", "fused",
                                                    "fitted",  "exported",  "failed"};

std::int64_t wallNowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace

const char* sessionStateName(SessionState state) {
  return kStateNames[static_cast<std::size_t>(state)];
}

Result<SessionState> parseSessionState(const std::string& name) {
  for (std::size_t i = 0; i < kStateNames.size(); ++i)
    if (name == kStateNames[i]) return static_cast<SessionState>(i);
  return Error(ErrorCode::kParse, "unknown session state '" + name + "'");
}

// The SQLite connection and its prepared statements' helpers.
struct SessionStore::Db {
  sqlite3* handle = nullptr;
  fs::path path;
  ~Db() {
    if (handle) sqlite3_close(handle);
  }
  Error error(const std::string& what) const {
    return Error(ErrorCode::kIo, "session index " + path.string() + ": " + what + ": " +
                                     (handle ? sqlite3_errmsg(handle) : "cannot open") +
                                     " (check the disk and permissions of the sessions folder)");
  }
  Status exec(const char* sql) const {
    char* message = nullptr;
    if (sqlite3_exec(handle, sql, nullptr, nullptr, &message) != SQLITE_OK) {
      std::string text = message ? message : "unknown error";
      sqlite3_free(message);
      return Error(ErrorCode::kIo, "session index " + path.string() + ": " + text);
    }
    return {};
  }
};

namespace {

// A prepared statement that finalizes itself.
class Statement {
 public:
  Statement(sqlite3* db, const char* sql) { rc_ = sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr); }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  bool ok() const { return rc_ == SQLITE_OK; }
  Statement& bind(int i, const std::string& text) {
    sqlite3_bind_text(stmt_, i, text.c_str(), static_cast<int>(text.size()), SQLITE_TRANSIENT);
    return *this;
  }
  Statement& bind(int i, std::int64_t value) {
    sqlite3_bind_int64(stmt_, i, value);
    return *this;
  }
  Statement& bind(int i, double value) {
    sqlite3_bind_double(stmt_, i, value);
    return *this;
  }
  int step() { return sqlite3_step(stmt_); }
  std::string text(int column) const {
    const unsigned char* t = sqlite3_column_text(stmt_, column);
    return t ? reinterpret_cast<const char*>(t) : "";
  }
  std::int64_t integer(int column) const { return sqlite3_column_int64(stmt_, column); }
  double real(int column) const { return sqlite3_column_double(stmt_, column); }

 private:
  sqlite3_stmt* stmt_ = nullptr;
  int rc_ = SQLITE_ERROR;
};

std::string newSessionId() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", &tm);
  std::random_device device;
  char suffix[8];
  std::snprintf(suffix, sizeof suffix, "%04x", static_cast<unsigned>(device() & 0xffffu));
  return std::string(stamp) + "-" + suffix;
}

SessionRecord recordFromRow(const Statement& s) {
  SessionRecord r;
  r.id = s.text(0);
  r.label = s.text(1);
  r.state = parseSessionState(s.text(2)).value_or(SessionState::kFailed);
  r.failedAt = parseSessionState(s.text(3)).value_or(SessionState::kCreated);
  r.reason = s.text(4);
  r.createdNs = s.integer(5);
  r.updatedNs = s.integer(6);
  r.dir = s.text(7);
  r.configName = s.text(8);
  return r;
}

constexpr const char* kSelect =
    "SELECT id, label, state, failed_at, reason, created_ns, updated_ns, dir, config FROM sessions";

}  // namespace

SessionStore::SessionStore(fs::path root, std::unique_ptr<Db> db)
    : root_(std::move(root)), db_(std::move(db)) {}
SessionStore::SessionStore(SessionStore&&) noexcept = default;
SessionStore& SessionStore::operator=(SessionStore&&) noexcept = default;
SessionStore::~SessionStore() = default;

Result<SessionStore> SessionStore::open(const fs::path& root) {
  std::error_code ec;
  fs::create_directories(root, ec);
  if (ec) {
    return Error(ErrorCode::kIo, "cannot create the sessions folder " + root.string() + ": " + ec.message() +
                                     " (choose another with --sessions DIR)");
  }
  auto db = std::make_unique<Db>();
  db->path = root / "sessions.db";
  if (sqlite3_open_v2(db->path.c_str(), &db->handle,
                      SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX,
                      nullptr) != SQLITE_OK) {
    return db->error("cannot open");
  }
  sqlite3_busy_timeout(db->handle, 10000);
  STATION_TRY(db->exec("PRAGMA journal_mode=WAL;"));
  STATION_TRY(db->exec("PRAGMA synchronous=FULL;"));
  // Deleted rows are overwritten with zeros, so `sessions delete` leaves no visitor data in free pages.
  STATION_TRY(db->exec("PRAGMA secure_delete=ON;"));
  STATION_TRY(
      db->exec("CREATE TABLE IF NOT EXISTS sessions("
               " id TEXT PRIMARY KEY, label TEXT NOT NULL, state TEXT NOT NULL, failed_at TEXT NOT NULL "
               "DEFAULT 'created',"
               " reason TEXT NOT NULL DEFAULT '', created_ns INTEGER NOT NULL, updated_ns INTEGER NOT NULL,"
               " dir TEXT NOT NULL, config TEXT NOT NULL);"
               "CREATE TABLE IF NOT EXISTS stages("
               " session_id TEXT NOT NULL REFERENCES sessions(id) ON DELETE CASCADE, stage TEXT NOT NULL,"
               " seconds REAL NOT NULL, peak_rss_bytes INTEGER NOT NULL, finished_ns INTEGER NOT NULL,"
               " PRIMARY KEY(session_id, stage));"));
  return SessionStore(fs::absolute(root), std::move(db));
}

Result<SessionRecord> SessionStore::create(const std::string& label, const std::string& configName) {
  SessionRecord r;
  for (int attempt = 0; attempt < 16; ++attempt) {
    r.id = newSessionId();
    r.dir = root_ / r.id;
    std::error_code ec;
    if (fs::create_directory(r.dir, ec)) break;
    if (ec)
      return Error(ErrorCode::kIo, "cannot create session folder " + r.dir.string() + ": " + ec.message());
    r.id.clear();
  }
  if (r.id.empty())
    return Error(ErrorCode::kInternal, "could not find a free session id in " + root_.string());
  r.label = label;
  r.configName = configName;
  r.createdNs = r.updatedNs = wallNowNs();
  Statement s(
      db_->handle,
      "INSERT INTO sessions(id, label, state, created_ns, updated_ns, dir, config) VALUES(?,?,?,?,?,?,?)");
  if (!s.ok()) return db_->error("prepare insert");
  s.bind(1, r.id).bind(2, label).bind(3, std::string(sessionStateName(r.state))).bind(4, r.createdNs);
  s.bind(5, r.updatedNs).bind(6, r.dir.string()).bind(7, configName);
  if (s.step() != SQLITE_DONE) return db_->error("insert session " + r.id);
  return r;
}

Result<SessionRecord> SessionStore::get(const std::string& id) const {
  Statement s(db_->handle, (std::string(kSelect) + " WHERE id = ?").c_str());
  if (!s.ok()) return db_->error("prepare select");
  s.bind(1, id);
  const int rc = s.step();
  if (rc == SQLITE_DONE) {
    return Error(ErrorCode::kNotFound, "no session '" + id + "' in " + root_.string() +
                                           " (`station sessions list` shows the ids; use --sessions DIR for "
                                           "another folder)");
  }
  if (rc != SQLITE_ROW) return db_->error("select session " + id);
  SessionRecord r = recordFromRow(s);
  Statement t(db_->handle,
              "SELECT stage, seconds, peak_rss_bytes FROM stages WHERE session_id = ? ORDER BY finished_ns");
  if (!t.ok()) return db_->error("prepare stages");
  t.bind(1, id);
  while (t.step() == SQLITE_ROW)
    r.stages.push_back({t.text(0), t.real(1), t.integer(2)});
  return r;
}

Result<std::vector<SessionRecord>> SessionStore::list() const {
  Statement s(db_->handle, (std::string(kSelect) + " ORDER BY created_ns DESC, id DESC").c_str());
  if (!s.ok()) return db_->error("prepare list");
  std::vector<SessionRecord> out;
  int rc;
  while ((rc = s.step()) == SQLITE_ROW)
    out.push_back(recordFromRow(s));
  if (rc != SQLITE_DONE) return db_->error("list sessions");
  return out;
}

Status SessionStore::setState(const std::string& id, SessionState state) {
  if (state == SessionState::kFailed)
    return Error(ErrorCode::kInvalidArgument, "setState(failed): use fail() with a reason");
  Statement s(db_->handle, "UPDATE sessions SET state = ?, reason = '', updated_ns = ? WHERE id = ?");
  if (!s.ok()) return db_->error("prepare update");
  s.bind(1, std::string(sessionStateName(state))).bind(2, wallNowNs()).bind(3, id);
  if (s.step() != SQLITE_DONE) return db_->error("update session " + id);
  if (sqlite3_changes(db_->handle) == 0) return get(id).error();
  return {};
}

Status SessionStore::fail(const std::string& id, const std::string& reason) {
  STATION_ASSIGN_OR_RETURN(const SessionRecord r, get(id));
  const SessionState lastGood = r.state == SessionState::kFailed ? r.failedAt : r.state;
  Statement s(db_->handle,
              "UPDATE sessions SET state = 'failed', failed_at = ?, reason = ?, updated_ns = ? WHERE id = ?");
  if (!s.ok()) return db_->error("prepare update");
  s.bind(1, std::string(sessionStateName(lastGood))).bind(2, reason).bind(3, wallNowNs()).bind(4, id);
  if (s.step() != SQLITE_DONE) return db_->error("mark session " + id + " failed");
  return {};
}

Status SessionStore::recordStage(const std::string& id, const StageTiming& timing) {
  Statement s(db_->handle,
              "INSERT OR REPLACE INTO stages(session_id, stage, seconds, peak_rss_bytes, finished_ns) "
              "VALUES(?,?,?,?,?)");
  if (!s.ok()) return db_->error("prepare stage");
  s.bind(1, id)
      .bind(2, timing.stage)
      .bind(3, timing.seconds)
      .bind(4, timing.peakRssBytes)
      .bind(5, wallNowNs());
  if (s.step() != SQLITE_DONE) return db_->error("record stage " + timing.stage + " of " + id);
  return {};
}

Status SessionStore::remove(const std::string& id) {
  STATION_ASSIGN_OR_RETURN(const SessionRecord r, get(id));
  std::error_code ec;
  fs::remove_all(r.dir, ec);
  if (ec) {
    return Error(ErrorCode::kIo, "cannot delete " + r.dir.string() + ": " + ec.message() +
                                     " (the index row is kept so you can retry)");
  }
  {
    Statement s(db_->handle, "DELETE FROM stages WHERE session_id = ?");
    if (!s.ok()) return db_->error("prepare delete");
    s.bind(1, id);
    if (s.step() != SQLITE_DONE) return db_->error("delete stages of " + id);
  }
  Statement s(db_->handle, "DELETE FROM sessions WHERE id = ?");
  if (!s.ok()) return db_->error("prepare delete");
  s.bind(1, id);
  if (s.step() != SQLITE_DONE) return db_->error("delete session " + id);
  // Leave no trace in the WAL either: fold it into the database file and truncate it.
  return db_->exec("PRAGMA wal_checkpoint(TRUNCATE);");
}

std::int64_t peakRssBytes() {
  rusage usage{};
  if (getrusage(RUSAGE_SELF, &usage) != 0) return 0;
  return static_cast<std::int64_t>(usage.ru_maxrss) * 1024;
}

}  // namespace station::acquisition
