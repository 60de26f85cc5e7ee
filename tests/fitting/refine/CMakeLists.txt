station_test(NAME refine_test LABEL fitting
  SOURCES refine_test.cpp
  DEPS station::refine)
