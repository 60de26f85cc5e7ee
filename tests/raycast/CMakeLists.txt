station_test(NAME raycast_test LABEL raycast
  SOURCES raycast_test.cpp
  DEPS station::raycast)
