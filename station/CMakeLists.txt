# station: the `station` program (CLI11). station_cli holds the commands and the session pipeline so tests
# can call them.
file(READ ${PROJECT_SOURCE_DIR}/config/demo.yaml STATION_DEMO_YAML)
configure_file(embedded_config.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/embedded_config.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/config/demo.yaml)

station_library(NAME cli
  SOURCES app.cpp exit_codes.cpp cmd_info.cpp cmd_render.cpp cmd_generic.cpp cmd_sim_preview.cpp cmd_run.cpp cmd_sessions.cpp
          cmd_devices.cpp cmd_validate.cpp station_config.cpp stage_config.cpp devices.cpp progress.cpp
          pipeline.cpp stage_capture.cpp stage_fuse.cpp stage_fit.cpp stage_export.cpp scoring.cpp previews.cpp
          report.cpp viewer.cpp motion_source.cpp session_command.cpp
          ${CMAKE_CURRENT_BINARY_DIR}/embedded_config.cpp
  PUBLIC_DEPS station::core station::meshio station::body station::animation station::export station::render
              station::sim station::store station::capture station::fusion station::scan_import station::scan_views station::avatar
              station::photo station::refine station::post station::measure station::drivers_record
              nlohmann_json::nlohmann_json
  PRIVATE_DEPS CLI11::CLI11)
target_compile_definitions(station_cli PRIVATE STATION_VERSION="${PROJECT_VERSION}"
  STATION_XITE_DIR="${PROJECT_SOURCE_DIR}/tests/viewers/node_modules/x_ite/dist")

add_executable(station main.cpp)
target_link_libraries(station PRIVATE station::cli)
station_target_settings(station)
