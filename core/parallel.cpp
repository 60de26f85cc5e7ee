#include "core/parallel.h"

#include <cstdlib>
#include <string>

namespace station {

unsigned workerCount() {
  static const unsigned count = [] {
    if (const char* env = std::getenv("STATION_THREADS")) {
      const long n = std::strtol(env, nullptr, 10);
      if (n >= 1 && n <= 256) return static_cast<unsigned>(n);
    }
    return std::max(1u, std::thread::hardware_concurrency());
  }();
  return count;
}

}  // namespace station
