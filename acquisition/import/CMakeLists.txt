# acquisition/import: third-party scanner files as the range input of a session (placed in the H-Anim frame).
station_library(NAME scan_import
  SOURCES scan_import.cpp
  PUBLIC_DEPS station::core station::fusion
  PRIVATE_DEPS station::meshio)
