# acquisition/import: third-party scanner files as the range input of a session (placed in the H-Anim frame).
station_library(NAME scan_import
  SOURCES scan_import.cpp
  PUBLIC_DEPS station::core station::fusion
  PRIVATE_DEPS station::meshio)

# Stand-in photos rendered of a scan, for sessions with a scan and no working camera.
station_library(NAME scan_views
  SOURCES scan_views.cpp
  PUBLIC_DEPS station::core
  PRIVATE_DEPS station::raycast station::render)
