station_test(NAME post_test LABEL fitting
  SOURCES post_test.cpp elbows_test.cpp
  DEPS station::post)
