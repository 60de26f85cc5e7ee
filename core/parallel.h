#pragma once
// parallelFor: runs body(begin, end) over chunks of [0, count) on all cores (dynamic scheduling).

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <thread>
#include <vector>

namespace station {

// Number of worker threads used by parallelFor (hardware concurrency, at least 1; STATION_THREADS overrides).
unsigned workerCount();

// Calls body(chunkBegin, chunkEnd) for consecutive chunks of at most `grain` items covering [0, count).
// Runs inline when one chunk suffices or one worker is configured. body must be thread-safe.
template <class Body>
void parallelFor(std::size_t count, std::size_t grain, Body&& body) {
  if (count == 0) return;
  grain = std::max<std::size_t>(grain, 1);
  const std::size_t chunks = (count + grain - 1) / grain;
  const unsigned workers = static_cast<unsigned>(std::min<std::size_t>(workerCount(), chunks));
  if (workers <= 1) {
    body(std::size_t{0}, count);
    return;
  }
  std::atomic<std::size_t> next{0};
  auto run = [&] {
    for (;;) {
      const std::size_t chunk = next.fetch_add(1, std::memory_order_relaxed);
      if (chunk >= chunks) return;
      const std::size_t begin = chunk * grain;
      body(begin, std::min(count, begin + grain));
    }
  };
  std::vector<std::jthread> threads;
  threads.reserve(workers - 1);
  for (unsigned i = 1; i < workers; ++i)
    threads.emplace_back(run);
  run();
}

}  // namespace station
