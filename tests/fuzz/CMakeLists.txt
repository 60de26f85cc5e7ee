# libFuzzer targets, one per reader (build with clang and -DSTATION_FUZZ=ON; see `make fuzz`).
foreach(reader obj ply stl vrml x3d config)
  add_executable(fuzz_${reader} fuzz_${reader}.cpp)
  target_link_libraries(fuzz_${reader} PRIVATE station::meshio)
  station_target_settings(fuzz_${reader})
  target_link_options(fuzz_${reader} PRIVATE -fsanitize=fuzzer)
endforeach()
