#include "tests/support/test_data.h"

#include <unistd.h>

#include <cstdlib>
#include <random>

namespace station::testing {

std::optional<std::filesystem::path> sharedDataDir() {
  std::filesystem::path dir;
  if (const char* env = std::getenv("STATION_DATA_DIR"); env && *env) {
    dir = env;
  } else {
    dir = std::filesystem::path(STATION_SOURCE_DIR) / ".." / "shared" / "data";
  }
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) return std::nullopt;
  return std::filesystem::weakly_canonical(dir, ec);
}

std::optional<std::filesystem::path> sharedDataFile(const std::string& relative) {
  auto dir = sharedDataDir();
  if (!dir) return std::nullopt;
  std::filesystem::path file = *dir / relative;
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) return std::nullopt;
  return file;
}

std::filesystem::path repoTestData() {
  return std::filesystem::path(STATION_SOURCE_DIR) / "tests" / "data";
}

std::filesystem::path makeTempDir(const std::string& tag) {
  std::random_device rd;
  const auto base = std::filesystem::temp_directory_path() /
                    ("station-test-" + tag + "-" + std::to_string(::getpid()) + "-" + std::to_string(rd()));
  std::filesystem::create_directories(base);
  return base;
}

}  // namespace station::testing
