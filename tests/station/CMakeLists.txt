station_test(NAME station_cli_test LABEL station
  SOURCES cli_test.cpp
  DEPS station::cli)

# Whole sessions on a small simulated booth through the command line.
station_test(NAME station_session_test LABEL station
  SOURCES session_test.cpp
  DEPS station::cli station::meshio nlohmann_json::nlohmann_json)
target_compile_definitions(station_session_test PRIVATE STATION_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Kill -9 at random moments, then resume: the same avatar as an uninterrupted run.
station_test(NAME station_kill_test LABEL station
  SOURCES kill_resume_test.cpp
  DEPS station::meshio station::store nlohmann_json::nlohmann_json)
target_compile_definitions(station_kill_test PRIVATE STATION_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  STATION_BINARY="$<TARGET_FILE:station>")
add_dependencies(station_kill_test station)
