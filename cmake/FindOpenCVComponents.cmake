# Finds the OpenCV 4 component libraries installed by Debian's per-module -dev packages
# (libopencv-core-dev, libopencv-imgproc-dev, ...), which ship no OpenCVConfig.cmake; the full
# libopencv-dev metapackage that has it pulls in VTK and Qt, which the station does not need.
# Defines imported targets opencv::<module> for each requested module.
find_path(OpenCVComponents_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
foreach(module IN LISTS OpenCVComponents_FIND_COMPONENTS)
  find_library(OpenCVComponents_${module}_LIBRARY NAMES opencv_${module} REQUIRED)
  if(NOT TARGET opencv::${module})
    add_library(opencv::${module} UNKNOWN IMPORTED)
    set_target_properties(opencv::${module} PROPERTIES
      IMPORTED_LOCATION "${OpenCVComponents_${module}_LIBRARY}"
      INTERFACE_INCLUDE_DIRECTORIES "${OpenCVComponents_INCLUDE_DIR}")
  endif()
endforeach()
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(OpenCVComponents REQUIRED_VARS OpenCVComponents_INCLUDE_DIR)
