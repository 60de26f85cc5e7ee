station_test(NAME avatar_test LABEL fitting
  SOURCES avatar_test.cpp motion_check_test.cpp
  DEPS station::avatar)
