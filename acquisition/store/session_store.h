#pragma once
// SessionStore: the sessions folder (one directory per session, DESIGN.md §5) and its SQLite index
// (sessions.db, WAL): id, visitor label, state machine, reason of a failure, per-stage timings, paths.
// The index is written after a stage's files are on disk, so a crash at any instant leaves the index at
// the last completed stage and `station resume` continues from there.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/result.h"

namespace station::acquisition {

// Where a session is in its life. Order matters: a later state means every earlier stage is done.
enum class SessionState { kCreated, kCapturing, kCaptured, kFused, kFitted, kExported, kFailed };
// "created", "capturing", ... (the values stored in the index and shown to people).
const char* sessionStateName(SessionState state);
// Parses a state name; error for an unknown one.
Result<SessionState> parseSessionState(const std::string& name);

// Time and peak memory of one stage of one session.
struct StageTiming {
  std::string stage;              // capture, fuse, fit, export, ...
  double seconds = 0;             // wall-clock
  std::int64_t peakRssBytes = 0;  // process peak resident set size at the end of the stage
};

// One row of the index.
struct SessionRecord {
  std::string id;     // e.g. 20261213-120501-7f3a
  std::string label;  // visitor label given by the operator ("" when none)
  SessionState state = SessionState::kCreated;
  SessionState failedAt = SessionState::kCreated;  // the last good state when state == kFailed
  std::string reason;                              // why it failed ("" otherwise)
  std::int64_t createdNs = 0;                      // wall clock (ns since the epoch)
  std::int64_t updatedNs = 0;
  std::filesystem::path dir;  // the session directory
  std::string configName;     // the config file it was run from
  std::vector<StageTiming> stages;
};

class SessionStore {
 public:
  // Opens (creating when absent) the sessions folder and its index. Errors name the path.
  static Result<SessionStore> open(const std::filesystem::path& root);
  SessionStore(SessionStore&&) noexcept;
  SessionStore& operator=(SessionStore&&) noexcept;
  ~SessionStore();

  const std::filesystem::path& root() const { return root_; }
  // Creates a new session: a fresh id, its directory, and an index row in state `created`.
  Result<SessionRecord> create(const std::string& label, const std::string& configName);
  // The session with this id; kNotFound (with the known ids' hint) when there is none.
  Result<SessionRecord> get(const std::string& id) const;
  // Every session, newest first.
  Result<std::vector<SessionRecord>> list() const;
  // Moves a session to a new state (any state but kFailed; use fail()).
  Status setState(const std::string& id, SessionState state);
  // Marks a session failed with a reason, remembering the last good state so resume can continue.
  Status fail(const std::string& id, const std::string& reason);
  // Records (or replaces) a stage's timing.
  Status recordStage(const std::string& id, const StageTiming& timing);
  // Removes every trace of a session: its directory and its index rows.
  Status remove(const std::string& id);

 private:
  struct Db;
  SessionStore(std::filesystem::path root, std::unique_ptr<Db> db);
  std::filesystem::path root_;
  std::unique_ptr<Db> db_;
};

// Peak resident set size of this process so far, bytes (0 when unknown).
std::int64_t peakRssBytes();

}  // namespace station::acquisition
