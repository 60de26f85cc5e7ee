station_test(NAME animation_test LABEL fitting
  SOURCES bvh_test.cpp retarget_test.cpp skinning_test.cpp motion_test.cpp
  DEPS station::animation)

# The bend requirement on the generic body, when the body library is part of the build.
if(TARGET station::body)
  station_test(NAME animation_body_test LABEL fitting
    SOURCES body_skinning_test.cpp
    DEPS station::animation station::body)
endif()
