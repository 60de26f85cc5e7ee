# fitting/post: post-processing of a refined body (seams, contour order and planes, shoulder, joints).
station_library(NAME post
  SOURCES post.cpp contours.cpp straddle.cpp shoulder.cpp crotch.cpp joints.cpp floor.cpp relax.cpp untangle.cpp elbows.cpp
  PUBLIC_DEPS station::core station::hanim station::body station::avatar station::refine station::measure
    Eigen3::Eigen
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
