# bench_refine: refinement/post/measurement quality and speed over the MakeHuman bodies, one JSON per body
# (included from tests/bench/CMakeLists.txt; run: bench_refine --out DIR [--docs docs/refine]).
add_executable(bench_refine ${PROJECT_SOURCE_DIR}/tests/bench/bench_refine.cpp)
target_link_libraries(bench_refine PRIVATE station::refine station::post station::measure station::sim station::meshio
                                           station::animation station_test_support nlohmann_json::nlohmann_json)
station_target_settings(bench_refine)
# BM_RefinePostMeasure/500k and its floors live in station_bench (tests/bench/bench_refine_speed.cpp).
target_sources(station_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/bench/bench_refine_speed.cpp)
target_link_libraries(station_bench PRIVATE station::refine station::post station::measure)
