# One Google Benchmark binary for the foundation: mesh I/O throughput and ray caster rates.
add_executable(station_bench bench_main.cpp bench_meshio.cpp bench_raycast.cpp)
target_link_libraries(station_bench PRIVATE station::meshio station::raycast station_test_support benchmark::benchmark embree)
station_target_settings(station_bench)
