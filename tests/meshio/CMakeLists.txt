station_test(NAME meshio_test LABEL meshio
  SOURCES meshio_test.cpp
  DEPS station::meshio)
