# fitting/export: H-Anim 1.1 VRML97, X3D 4 / HAnim 2.0 and glTF 2.0 binary exporters, posed PLY/OBJ.
station_library(NAME export
  SOURCES export_model.cpp wrl.cpp x3d.cpp glb.cpp posed_mesh.cpp texture_file.cpp
  PUBLIC_DEPS station::core station::hanim station::body station::animation station::avatar
  PRIVATE_DEPS station::meshio nlohmann_json::nlohmann_json opencv::core opencv::imgproc opencv::imgcodecs)
