#pragma once
// Scripted device faults of simulated sources, for reliability tests: timeouts, disconnect after N frames,
// corrupt frames, a slow device, reconnect after a delay.

#include <cstdint>
#include <set>

#include "core/result.h"

namespace station::sim {

// Which faults one simulated device shows; frame numbers count reads that produced a frame, from 0, per run.
struct FaultOptions {
  std::set<std::uint64_t> timeoutAt;  // read number k (0-based, counting every read) returns kTimeout once
  std::int64_t disconnectAfter = -1;  // after this many delivered frames the device disconnects; -1 = never
  std::set<std::uint64_t> corruptAt;  // these frame numbers are delivered with status Corrupt
  int slowMs = 0;             // extra latency per frame, ms, [0, 60000]; beyond the read timeout = kTimeout
  int reconnectAfterMs = -1;  // a disconnected device can be configured again after this, ms; -1 = never
  std::int64_t endAfter =
      -1;  // a finite capture: after this many frames every read is kEndOfStream; -1 = never
  bool any() const {
    return !timeoutAt.empty() || disconnectAfter >= 0 || !corruptAt.empty() || slowMs > 0 || endAfter >= 0;
  }
};

// What the next read does.
enum class FaultAction { kDeliver, kDeliverCorrupt, kTimeout, kDisconnect, kEndOfStream };

// The fault state of one device across reads, runs and reconnects. Time is passed in (ms) for testability.
class FaultInjector {
 public:
  explicit FaultInjector(FaultOptions options) : options_(std::move(options)) {}
  // Decides the next read with the given timeout; `nowMs` is the caller's steady clock.
  FaultAction nextRead(int timeoutMs, std::int64_t nowMs);
  // Whether the device can be opened now (false while disconnected and the reconnect delay has not passed).
  bool available(std::int64_t nowMs) const;
  // A new run (after configure/start): counters restart; a reconnected device stays connected.
  void restart();
  // Frames delivered in this run.
  std::uint64_t delivered() const { return delivered_; }
  bool disconnected() const { return disconnected_; }
  const FaultOptions& options() const { return options_; }

 private:
  FaultOptions options_;
  std::uint64_t reads_ = 0;
  std::uint64_t delivered_ = 0;
  bool disconnected_ = false;
  bool reconnected_ = false;  // came back once: no further disconnects
  std::int64_t disconnectedAtMs_ = 0;
};

}  // namespace station::sim
