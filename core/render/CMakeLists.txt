# core/render: depth / triangle-id / incidence renders and shaded RGB photos by ray casting (sim and previews).
station_library(NAME render
  SOURCES render.cpp
  PUBLIC_DEPS station::core station::raycast)
