station_test(NAME core_test LABEL core
  SOURCES result_test.cpp mesh_test.cpp camera_test.cpp units_test.cpp fs_test.cpp image_test.cpp
          config_test.cpp log_test.cpp parallel_test.cpp
  DEPS station::core)
