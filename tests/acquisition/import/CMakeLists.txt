# Scan import: units, up axis, facing and placement; refusal of meshes that cannot be a standing person.
station_test(NAME scan_import_test LABEL acquisition
  SOURCES scan_import_test.cpp
  DEPS station::scan_import station::meshio station::sim)

# Views of a scan: framing, outline, colours, refusals.
station_test(NAME scan_views_test LABEL acquisition
  SOURCES scan_views_test.cpp
  DEPS station::scan_views station::sim)
