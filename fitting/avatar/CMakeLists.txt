# fitting/avatar: one visitor's body on the generic structure (shape + capture pose), posing and inverse skinning.
station_library(NAME avatar
  SOURCES avatar.cpp avatar_io.cpp motion_check.cpp
  PUBLIC_DEPS station::core station::hanim station::body station::animation Eigen3::Eigen
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
