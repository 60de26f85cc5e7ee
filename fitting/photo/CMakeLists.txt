# fitting/photo: photo-cloning (silhouettes, features, skeleton, posture, rough + fine skin fit, face, texture).
station_library(NAME photo
  SOURCES photo_clone.cpp posture.cpp photo_options.cpp features_json.cpp silhouette.cpp plane_features.cpp shape_fit.cpp shoulder_fit.cpp
          texture.cpp view_checks.cpp head_fit.cpp smooth_field.cpp raster.cpp hand_fit.cpp
  PUBLIC_DEPS station::core station::hanim station::body station::animation station::avatar Eigen3::Eigen
  PRIVATE_DEPS station::raycast nlohmann_json::nlohmann_json opencv::core opencv::imgproc)
