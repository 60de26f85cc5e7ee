station_test(NAME measure_test LABEL fitting
  SOURCES measure_test.cpp
  DEPS station::measure station::sim)
