station_test(NAME hanim_test LABEL fitting
  SOURCES hanim_test.cpp
  DEPS station::hanim)
