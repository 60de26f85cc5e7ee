#include "station/progress.h"

#include <cmath>
#include <cstdio>
#include <ostream>

#include "core/log.h"

namespace station {

namespace {

double seconds(std::chrono::steady_clock::duration d) {
  return std::chrono::duration<double>(d).count();
}

std::string fixed(double value, int decimals) {
  char text[32];
  std::snprintf(text, sizeof text, "%.*f", decimals, value);
  return text;
}

}  // namespace

bool parseProgressMode(const std::string& text, ProgressMode& mode) {
  if (text == "auto")
    mode = ProgressMode::kAuto;
  else if (text == "bar")
    mode = ProgressMode::kBar;
  else if (text == "plain")
    mode = ProgressMode::kPlain;
  else if (text == "json")
    mode = ProgressMode::kJson;
  else if (text == "quiet")
    mode = ProgressMode::kQuiet;
  else
    return false;
  return true;
}

Progress::Progress(std::ostream& out, ProgressMode mode, bool isTerminal) : out_(out), mode_(mode) {
  if (mode_ == ProgressMode::kAuto) mode_ = isTerminal ? ProgressMode::kBar : ProgressMode::kPlain;
}

void Progress::event(ProgressEvent e) {
  std::lock_guard lock(mutex_);
  const auto now = std::chrono::steady_clock::now();
  if (e.kind == "stage-start") {
    stage_ = e.stage;
    stageStart_ = now;
  }
  switch (mode_) {
    case ProgressMode::kQuiet:
      return;
    case ProgressMode::kJson:
      out_ << "{\"t\":" << fixed(seconds(now - start_), 3) << ",\"kind\":\"" << jsonEscape(e.kind)
           << "\",\"stage\":\"" << jsonEscape(e.stage) << "\",\"device\":\"" << jsonEscape(e.device)
           << "\",\"done\":" << e.done << ",\"total\":" << e.total << ",\"message\":\""
           << jsonEscape(e.message) << "\"}\n"
           << std::flush;
      return;
    case ProgressMode::kPlain:
      // Device-level progress is too chatty for plain lines: only stage boundaries, warnings and errors.
      if (e.kind == "progress" && !e.device.empty()) return;
      if (e.kind == "stage-start") e.message = "started";
      out_ << "[" << fixed(seconds(now - start_), 1) << " s] " << (e.stage.empty() ? "" : e.stage + ": ")
           << (e.kind == "warning" ? "warning: "
               : e.kind == "error" ? "error: "
                                   : "")
           << e.message;
      if (e.kind == "progress" && e.total > 0) out_ << " (" << fixed(100.0 * e.done / e.total, 0) << "%)";
      out_ << "\n" << std::flush;
      return;
    case ProgressMode::kBar:
    case ProgressMode::kAuto:
      bar(e);
      return;
  }
}

void Progress::bar(const ProgressEvent& e) {
  const auto now = std::chrono::steady_clock::now();
  if (e.kind == "progress" && e.total > 0) {
    const double share = std::min(1.0, e.done / e.total);
    const double elapsed = seconds(now - stageStart_);
    const int width = 30;
    const int filled = static_cast<int>(std::round(share * width));
    std::string line = "\r" + stage_ + " [" + std::string(filled, '#') + std::string(width - filled, '.') +
                       "] " + fixed(100.0 * share, 0) + "% " + fixed(elapsed, 1) + " s";
    if (share > 0.02 && share < 1.0) line += ", ~" + fixed(elapsed * (1.0 - share) / share, 1) + " s left";
    if (!e.message.empty()) line += "  " + e.message;
    out_ << line << "\033[K" << std::flush;
    barOpen_ = true;
    return;
  }
  if (barOpen_) out_ << "\n";
  barOpen_ = false;
  if (e.kind == "stage-end") {
    out_ << e.stage << ": " << e.message << " (" << fixed(seconds(now - stageStart_), 2) << " s)\n";
  } else if (e.kind == "warning") {
    out_ << "warning: " << e.message << "\n";
  } else if (e.kind == "error") {
    out_ << "error: " << e.message << "\n";
  } else if (e.kind != "stage-start" && e.kind != "progress") {
    out_ << e.message << "\n";
  }
  out_ << std::flush;
}

}  // namespace station
