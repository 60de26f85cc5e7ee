station_test(NAME station_cli_test LABEL station
  SOURCES cli_test.cpp
  DEPS station::cli)

# Whole sessions on a small simulated booth through the command line.
station_test(NAME station_session_test LABEL station
  SOURCES session_test.cpp
  DEPS station::cli station::meshio nlohmann_json::nlohmann_json)

# Kill -9 at random moments, then resume: the same avatar as an uninterrupted run.
station_test(NAME station_kill_test LABEL station
  SOURCES kill_resume_test.cpp
  DEPS station::meshio station::store nlohmann_json::nlohmann_json)
target_compile_definitions(station_kill_test PRIVATE
  STATION_BINARY="$<TARGET_FILE:station>")
add_dependencies(station_kill_test station)

# The report as a user sees it: a session on the small booth, then report.html in headless Chromium (every
# picture decodes, the embedded X_ITE viewer plays the avatar, nothing fetched from the network).
set(_report_sessions ${CMAKE_CURRENT_BINARY_DIR}/report_sessions)
add_test(NAME station_report_session
  COMMAND bash -c "rm -rf '${_report_sessions}' && '$<TARGET_FILE:station>' run '${PROJECT_SOURCE_DIR}/tests/data/station/small-booth.yaml' --sessions '${_report_sessions}' --events plain")
set_tests_properties(station_report_session PROPERTIES LABELS station FIXTURES_SETUP station_report TIMEOUT 600)
_station_viewer_test(station_report_chromium station_report TRUE
  --skip-if-missing ${PROJECT_SOURCE_DIR}/tests/viewers/node_modules/puppeteer-core --
  node ${PROJECT_SOURCE_DIR}/tests/viewers/report_check.mjs ${_report_sessions} --shot ${CMAKE_CURRENT_BINARY_DIR}/report_page.png)

# report.html's parts that an operator reads (the measurement table).
station_test(NAME station_report_test LABEL station
  SOURCES report_test.cpp
  DEPS station::cli nlohmann_json::nlohmann_json)

# Scoring statistics against the truth.
station_test(NAME station_scoring_test LABEL station
  SOURCES scoring_test.cpp
  DEPS station::cli)
