# acquisition tests: one suite per sub-folder that exists.
foreach(sub capture store fusion import)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
