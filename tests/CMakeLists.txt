# Test support, unit tests per module, fuzz targets and benchmarks.
if(STATION_TESTS OR STATION_BENCH)
  add_library(station_test_support STATIC support/test_data.cpp)
  target_include_directories(station_test_support PUBLIC ${PROJECT_SOURCE_DIR})
  target_compile_definitions(station_test_support PUBLIC STATION_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(station_test_support PUBLIC GTest::gtest station::core)
  station_target_settings(station_test_support)
endif()

if(STATION_TESTS)
  add_library(station_test_main STATIC support/test_main.cpp)
  target_link_libraries(station_test_main PUBLIC station_test_support GTest::gtest)
  station_target_settings(station_test_main)
  # First, so station_viewer_checks() exists for the suites below that check their exports.
  add_subdirectory(viewers)
  foreach(suite core meshio raycast drivers sim acquisition fitting station)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${suite}/CMakeLists.txt)
      add_subdirectory(${suite})
    endif()
  endforeach()
endif()

if(STATION_FUZZ)
  add_subdirectory(fuzz)
endif()

if(STATION_BENCH)
  add_subdirectory(bench)
endif()
