# fitting/refine: range refinement of a photo-cloned body (alignment, posture, projection onto the scan).
station_library(NAME refine
  SOURCES scan_index.cpp align.cpp posture.cpp head.cpp lengths.cpp bust_row.cpp project.cpp refine.cpp
  PUBLIC_DEPS station::core station::raycast station::hanim station::body station::avatar Eigen3::Eigen
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
