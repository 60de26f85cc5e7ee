station_test(NAME photo_test LABEL fitting
  SOURCES photo_clone_test.cpp photo_posture_test.cpp photo_face_test.cpp photo_legs_test.cpp
          photo_joints_test.cpp photo_side_test.cpp photo_extremities_test.cpp photo_shoulder_test.cpp
          photo_posture_stability_test.cpp
          photo_bench_test.cpp
  DEPS station::photo station::sim station::render station::raycast)
# Quality/speed benchmark over the MakeHuman bodies (writes JSON + PNG); not a ctest.
add_executable(photo_bench photo_bench.cpp)
target_link_libraries(photo_bench PRIVATE station::photo station::sim station::render station::raycast station_test_support
                                          nlohmann_json::nlohmann_json)
station_target_settings(photo_bench)
