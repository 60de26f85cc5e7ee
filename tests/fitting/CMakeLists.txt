# Tests of fitting/: one folder per sub-module, each added when present.
foreach(sub hanim body animation avatar export photo refine post measure)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
