# fitting/hanim: the H-Anim LOA-2 joint, segment and site tables as code.
station_library(NAME hanim
  SOURCES hanim.cpp
  PUBLIC_DEPS Eigen3::Eigen)
