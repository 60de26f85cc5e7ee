# libFuzzer targets, one per reader (build with clang and -DSTATION_FUZZ=ON; see `make fuzz`).
# The library each reader lives in: fuzz_libs_<reader>, station::meshio when not set.
set(fuzz_libs_replay station::drivers_record)
foreach(reader obj ply stl vrml x3d config replay)
  add_executable(fuzz_${reader} fuzz_${reader}.cpp)
  if(DEFINED fuzz_libs_${reader})
    target_link_libraries(fuzz_${reader} PRIVATE ${fuzz_libs_${reader}})
  else()
    target_link_libraries(fuzz_${reader} PRIVATE station::meshio)
  endif()
  station_target_settings(fuzz_${reader})
  target_link_options(fuzz_${reader} PRIVATE -fsanitize=fuzzer)
endforeach()
