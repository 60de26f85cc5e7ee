# fitting/body: the generic structured H-Anim body (skeleton + contour-grid skin + weights + UVs + sites).
station_library(NAME body
  SOURCES generic_body.cpp grid_builder.cpp body_attributes.cpp body_check.cpp torso_rings.cpp
  PUBLIC_DEPS station::core station::hanim
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
