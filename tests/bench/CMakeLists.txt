# One Google Benchmark binary: mesh I/O throughput, ray caster rates, skinning cost, photo-cloning.
add_executable(station_bench bench_main.cpp bench_meshio.cpp bench_raycast.cpp bench_animation.cpp bench_export.cpp
                            bench_sim.cpp bench_fusion.cpp bench_photo.cpp)
target_link_libraries(station_bench PRIVATE station::meshio station::raycast station::animation station::body station::export station::sim
                                            station_test_support benchmark::benchmark embree)
target_link_libraries(station_bench PRIVATE station::fusion station::photo nlohmann_json::nlohmann_json)
station_target_settings(station_bench)
include(${PROJECT_SOURCE_DIR}/tests/fitting/refine/bench_refine.cmake)  # bench_refine (refine/post/measure)
