# Simulated booth and renderer tests; the driver contract suite runs on the sim sources.
station_test(NAME sim_test LABEL sim
  SOURCES fixtures.cpp render_test.cpp body_test.cpp noise_test.cpp booth_test.cpp sources_test.cpp
  DEPS station::sim station_driver_contract nlohmann_json::nlohmann_json)
