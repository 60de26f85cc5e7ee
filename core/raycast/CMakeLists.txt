# core/raycast: the Embree 3 ray caster (every rtc* call is in ray_caster.cpp).
station_library(NAME raycast
  SOURCES ray_caster.cpp
  PUBLIC_DEPS station::core
  PRIVATE_DEPS embree)
