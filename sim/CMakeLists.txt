# sim: the simulated booth (reference bodies, rig, seeded noise, faults, ground truth, sim driver sources).
station_library(NAME sim
  SOURCES body.cpp builtin_body.cpp makehuman.cpp skeleton_pose.cpp rig.cpp noise.cpp faults.cpp booth.cpp
          sim_config.cpp truth.cpp preview.cpp sources.cpp
  PUBLIC_DEPS station::core station::render station::raycast station::meshio station::drivers_api
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
