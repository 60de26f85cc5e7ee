#include "core/parallel.h"

#include <gtest/gtest.h>

#include <mutex>
#include <numeric>

namespace station {
namespace {

TEST(Parallel, CoversEveryIndexOnce) {
  for (std::size_t count : {0u, 1u, 15u, 1000u, 100003u}) {
    std::vector<int> hits(count, 0);
    parallelFor(count, 64, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i)
        ++hits[i];
    });
    for (std::size_t i = 0; i < count; ++i)
      ASSERT_EQ(hits[i], 1) << "index " << i << " of " << count;
  }
  EXPECT_GE(workerCount(), 1u);
}

}  // namespace
}  // namespace station
