#include "sim/faults.h"

namespace station::sim {

FaultAction FaultInjector::nextRead(int timeoutMs, std::int64_t nowMs) {
  const std::uint64_t read = reads_++;
  if (disconnected_) return FaultAction::kDisconnect;
  if (!reconnected_ && options_.disconnectAfter >= 0 &&
      delivered_ >= static_cast<std::uint64_t>(options_.disconnectAfter)) {
    disconnected_ = true;
    disconnectedAtMs_ = nowMs;
    return FaultAction::kDisconnect;
  }
  if (options_.timeoutAt.count(read)) return FaultAction::kTimeout;
  if (options_.endAfter >= 0 && delivered_ >= static_cast<std::uint64_t>(options_.endAfter)) {
    return FaultAction::kEndOfStream;
  }
  if (options_.slowMs > timeoutMs) return FaultAction::kTimeout;
  const std::uint64_t frame = delivered_++;
  return options_.corruptAt.count(frame) ? FaultAction::kDeliverCorrupt : FaultAction::kDeliver;
}

bool FaultInjector::available(std::int64_t nowMs) const {
  if (!disconnected_) return true;
  return options_.reconnectAfterMs >= 0 && nowMs - disconnectedAtMs_ >= options_.reconnectAfterMs;
}

void FaultInjector::restart() {
  reads_ = 0;
  delivered_ = 0;
  if (disconnected_) {
    disconnected_ = false;
    reconnected_ = true;
  }
}

}  // namespace station::sim
