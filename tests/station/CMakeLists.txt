station_test(NAME station_cli_test LABEL station
  SOURCES cli_test.cpp
  DEPS station::cli)
