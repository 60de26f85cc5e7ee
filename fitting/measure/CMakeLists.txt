# fitting/measure: tape-measure body measurements (ISO 8559-1 names) on the avatar or any mesh.
station_library(NAME measure
  SOURCES section.cpp arm.cpp measure.cpp
  PUBLIC_DEPS station::core station::hanim station::body station::avatar Eigen3::Eigen
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
