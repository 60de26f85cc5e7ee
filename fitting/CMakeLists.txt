# fitting: generic body, photo-cloning, refinement, post-processing, measurements, animation, exporters.
# Each sub-module adds itself when its folder has a CMakeLists.txt (dependency order).
foreach(sub hanim body animation avatar export photo refine post measure)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
