# drivers/api: frames, modes, device info, calibration, the source state machine and the driver registry.
station_library(NAME drivers_api
  SOURCES types.cpp source.cpp registry.cpp
  PUBLIC_DEPS station::core)
