#pragma once
// Progress of a session, published as events: a bar per stage on a terminal, plain lines otherwise, or
// JSON lines (`--events json`, the same events the operator console reads). Thread-safe.

#include <chrono>
#include <iosfwd>
#include <memory>
#include <mutex>
#include <string>

namespace station {

// One thing that happened: a stage started/advanced/finished, a device made progress, a warning.
struct ProgressEvent {
  std::string kind;     // stage-start, progress, stage-end, warning, error, session
  std::string stage;    // capture, fuse, fit, export, report
  std::string device;   // device id for capture progress ("" otherwise)
  double done = 0;      // units done
  double total = 0;     // units expected (0 = unknown)
  std::string message;  // human text
};

// Where events go.
enum class ProgressMode { kAuto, kBar, kPlain, kJson, kQuiet };

class Progress {
 public:
  // kAuto chooses kBar when `out` is a terminal (stderr/stdout tty), else kPlain.
  Progress(std::ostream& out, ProgressMode mode, bool isTerminal);
  void event(ProgressEvent e);

 private:
  void bar(const ProgressEvent& e);
  std::ostream& out_;
  ProgressMode mode_;
  std::mutex mutex_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point stageStart_ = start_;
  std::string stage_;
  bool barOpen_ = false;
};

// Parses "auto", "bar", "plain", "json", "quiet".
bool parseProgressMode(const std::string& text, ProgressMode& mode);

}  // namespace station
