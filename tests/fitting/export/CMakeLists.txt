# fitting/export tests: the encoded files parsed back, then a fixture that writes the generic avatar's exports
# (built-in walk, and the CMU salsa clip when the shared data is there) for the real-client viewer checks.
station_test(NAME export_test LABEL fitting
  SOURCES export_test.cpp
  DEPS station::export station::meshio pugixml::pugixml nlohmann_json::nlohmann_json)
# GCC 12 reports a false -Wmaybe-uninitialized inside libstdc++'s std::regex when optimising (worst with ASan).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(export_test PRIVATE -Wno-maybe-uninitialized)
endif()

add_executable(export_fixture export_fixture.cpp)
target_link_libraries(export_fixture PRIVATE station::export)
station_target_settings(export_fixture)

if(DEFINED ENV{STATION_DATA_DIR})
  set(_export_data $ENV{STATION_DATA_DIR})
else()
  set(_export_data ${PROJECT_SOURCE_DIR}/../shared/data)
endif()
set(_export_salsa ${_export_data}/motion/cmu/cmu_60_12_salsa_lead_scaled.bvh)
set(_export_out ${CMAKE_CURRENT_BINARY_DIR}/exports)

if(EXISTS ${_export_salsa})
  add_test(NAME export_fixture_write COMMAND export_fixture ${_export_out} ${_export_salsa} salsa)
else()
  add_test(NAME export_fixture_write COMMAND export_fixture ${_export_out})
endif()
set_tests_properties(export_fixture_write PROPERTIES LABELS fitting FIXTURES_SETUP fitting_export_files TIMEOUT 300)

station_viewer_checks(NAME export_walk
  WRL ${_export_out}/walk/avatar.wrl X3D ${_export_out}/walk/avatar.x3d GLB ${_export_out}/walk/avatar.glb
  JOINT l_shoulder DEPENDS fitting_export_files)
# The .glb with a second animation (a named pose, as sessions write the capture pose).
station_viewer_checks(NAME export_walk_pose GLB ${_export_out}/walk/avatar_pose.glb DEPENDS fitting_export_files)
# view3dscene 4.2 expands nested PROTO instances slowly: tovrmlx3d shows each Segment copied once per
# ancestor Joint (748 Shapes for 62 segment parts at LOA 2), and the .wrl took 55-60 s of CPU before its
# first frame here, so its two .wrl checks get 300 s instead of the default 60 s.
set(_export_wrl_v3d export_walk_wrl_view3dscene)
if(EXISTS ${_export_salsa})
  list(APPEND _export_wrl_v3d export_salsa_wrl_view3dscene)
  station_viewer_checks(NAME export_salsa
    WRL ${_export_out}/salsa/avatar.wrl X3D ${_export_out}/salsa/avatar.x3d GLB ${_export_out}/salsa/avatar.glb
    DEPENDS fitting_export_files)
else()
  add_test(NAME export_salsa_viewers COMMAND bash -c "echo 'SKIP: ${_export_salsa} not found at configure time'; exit 77")
  set_tests_properties(export_salsa_viewers PROPERTIES LABELS viewers SKIP_RETURN_CODE 77)
endif()
set_tests_properties(${_export_wrl_v3d} PROPERTIES ENVIRONMENT "VIEWER_TIMEOUT_S=300" TIMEOUT 360)
