station_test(NAME body_test LABEL fitting
  SOURCES body_test.cpp
  DEPS station::body)
