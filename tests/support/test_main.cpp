// Test main: quiet logging unless STATION_LOG asks for more, then run every test.
#include <gtest/gtest.h>

#include "core/log.h"

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  station::LogOptions options;
  options.level = "warn";
  (void)station::setupLogging(options);
  return RUN_ALL_TESTS();
}
