# fitting/animation: BVH reading, retargeting to H-Anim joints, pose evaluation, skinning, built-in motion.
station_library(NAME animation
  SOURCES bvh.cpp skeleton.cpp motion.cpp name_maps.cpp retarget.cpp skinning.cpp default_motion.cpp
  PUBLIC_DEPS station::core station::hanim Eigen3::Eigen)
