#pragma once
// Where tests find reference data (../shared/data or $STATION_DATA_DIR) and the repo's own tests/data.

#include <gtest/gtest.h>

#include <filesystem>
#include <optional>
#include <string>

namespace station::testing {

// The shared reference data directory, or nullopt when it is absent.
std::optional<std::filesystem::path> sharedDataDir();
// A file under the shared data directory, or nullopt when that file is absent.
std::optional<std::filesystem::path> sharedDataFile(const std::string& relative);
// The repository's tests/data directory (seed files made by us).
std::filesystem::path repoTestData();
// A fresh empty temporary directory for one test (removed at exit of the process).
std::filesystem::path makeTempDir(const std::string& tag);

}  // namespace station::testing

// Declares `var` as the path of a shared data file, or skips the test with a message when it is absent.
#define STATION_REQUIRE_SHARED(var, relative)                                                  \
  auto var##_optional = ::station::testing::sharedDataFile(relative);                          \
  if (!var##_optional)                                                                         \
    GTEST_SKIP() << "shared data file " << (relative)                                          \
                 << " not found (set STATION_DATA_DIR or put ../shared/data beside the repo)"; \
  const std::filesystem::path var = *var##_optional
