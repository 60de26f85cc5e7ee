station_test(NAME capture_test LABEL acquisition
  SOURCES capture_test.cpp
  DEPS station::capture station::sim)
