# core: Result/Error, logging, config, files, images, camera, mesh vocabulary and helpers.
station_library(NAME core
  SOURCES result.cpp fs.cpp mesh.cpp image.cpp camera.cpp camera_json.cpp units.cpp parallel.cpp log.cpp config.cpp
  PUBLIC_DEPS Eigen3::Eigen spdlog::spdlog yaml-cpp nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE_DEPS opencv::core opencv::imgproc opencv::imgcodecs ZLIB::ZLIB)

add_subdirectory(meshio)
add_subdirectory(raycast)
add_subdirectory(render)
