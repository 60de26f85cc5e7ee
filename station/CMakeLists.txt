# station: the `station` program (CLI11). station_cli holds the commands so tests can call them.
station_library(NAME cli
  SOURCES app.cpp exit_codes.cpp cmd_info.cpp cmd_generic.cpp cmd_sim_preview.cpp
  PUBLIC_DEPS station::core station::meshio station::body station::animation station::export station::render
              station::sim
  PRIVATE_DEPS CLI11::CLI11)
target_compile_definitions(station_cli PRIVATE STATION_VERSION="${PROJECT_VERSION}")

add_executable(station main.cpp)
target_link_libraries(station PRIVATE station::cli)
station_target_settings(station)
