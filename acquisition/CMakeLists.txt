# acquisition: capture orchestration, session store, range fusion, scan import (each sub-folder one library).
foreach(sub capture store fusion import)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
