# core/meshio: mesh file readers and writers.
station_library(NAME meshio
  SOURCES mesh_io.cpp obj.cpp ply.cpp stl.cpp vrml.cpp x3d.cpp scene.cpp
  PUBLIC_DEPS station::core
  PRIVATE_DEPS pugixml::pugixml)
