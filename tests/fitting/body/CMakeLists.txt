station_test(NAME body_test LABEL fitting
  SOURCES body_test.cpp torso_rings_test.cpp
  DEPS station::body)
