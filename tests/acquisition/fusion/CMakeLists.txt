# Range fusion: synthetic spheres rendered by core/render, bad inputs, scan files, and the built-in visitor in sim.
station_test(NAME fusion_test LABEL acquisition
  SOURCES fusion_fixtures.cpp fusion_test.cpp fusion_config_test.cpp scan_io_test.cpp fusion_sim_test.cpp
  DEPS station::fusion station::render station::raycast station::sim)
