# acquisition/fusion: depth frames -> one triangle surface (sparse TSDF, carving, marching cubes, cleanup).
station_library(NAME fusion
  SOURCES fusion.cpp fusion_config.cpp depth_filter.cpp tsdf_volume.cpp marching_cubes.cpp mesh_cleanup.cpp
          scan_io.cpp
  PUBLIC_DEPS station::core station::drivers_api)
