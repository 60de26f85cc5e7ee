# station_viewer_checks(NAME <n> [WRL <file>] [X3D <file>] [GLB <file>] DEPENDS <fixture>...
#                       [JOINT <name>] [ALLOW_STILL_VIEW3DSCENE] [VIEW3DSCENE_TIMES "<t1> <t2>"])
# Adds ctest tests (label `viewers`) that check exported avatars in real clients:
#   .x3d  xmllint against the X3D 4.0 schema, X_ITE (loads, no console error, skin moves), view3dscene
#   .wrl  X_ITE and view3dscene
#   .glb  Khronos glTF validator, three.js GLTFLoader (one bone per joint, skin moves)
# The files are made by other tests: DEPENDS names the ctest fixture(s) those tests set up
# (FIXTURES_SETUP), and every check here requires them (FIXTURES_REQUIRED).
# JOINT: a joint the animation drives (DEF or H-Anim name); X_ITE must see it rotate.
# ALLOW_STILL_VIEW3DSCENE: accept a view3dscene image that does not change between the two times.
# VIEW3DSCENE_TIMES: the two animation times in seconds for view3dscene (default "0.5 1.0").
# Each check skips (exit 77) when its tool, Chromium or tests/viewers/node_modules is absent.

set(_STATION_VIEWERS_DIR ${CMAKE_CURRENT_LIST_DIR} CACHE INTERNAL "tests/viewers source folder")

# _station_viewer_test(<name> <fixtures> <gui> <command>...): one ctest test run through run.sh.
function(_station_viewer_test name fixtures gui)
  add_test(NAME ${name} COMMAND bash ${_STATION_VIEWERS_DIR}/run.sh ${ARGN})
  set_tests_properties(${name} PROPERTIES LABELS viewers SKIP_RETURN_CODE 77 TIMEOUT 180)
  if(fixtures)
    set_tests_properties(${name} PROPERTIES FIXTURES_REQUIRED "${fixtures}")
  endif()
  if(gui)
    # One browser or Xvfb at a time: the machine has 2 cores, SwiftShader is CPU-bound.
    set_tests_properties(${name} PROPERTIES RESOURCE_LOCK station_viewers_gui)
  endif()
endfunction()

function(station_viewer_checks)
  cmake_parse_arguments(ARG "ALLOW_STILL_VIEW3DSCENE" "NAME;WRL;X3D;GLB;JOINT;VIEW3DSCENE_TIMES" "DEPENDS" ${ARGN})
  if(NOT ARG_NAME)
    message(FATAL_ERROR "station_viewer_checks: NAME is required")
  endif()
  if(NOT ARG_DEPENDS)
    message(FATAL_ERROR "station_viewer_checks(${ARG_NAME}): DEPENDS <fixture> is required (the fixture of the test that writes the files)")
  endif()
  if(NOT ARG_WRL AND NOT ARG_X3D AND NOT ARG_GLB)
    message(FATAL_ERROR "station_viewer_checks(${ARG_NAME}): give at least one of WRL, X3D, GLB")
  endif()
  if(ARG_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "station_viewer_checks(${ARG_NAME}): unknown arguments ${ARG_UNPARSED_ARGUMENTS}")
  endif()
  set(dir ${_STATION_VIEWERS_DIR})
  set(modules ${dir}/node_modules)
  set(shots ${CMAKE_CURRENT_BINARY_DIR}/viewer_shots/${ARG_NAME})
  set(fixtures "${ARG_DEPENDS}")
  set(motion --require-motion)
  if(ARG_ALLOW_STILL_VIEW3DSCENE)
    set(motion "")
  endif()
  set(joint "")
  if(ARG_JOINT)
    set(joint ${ARG_JOINT})
  endif()

  if(ARG_X3D)
    _station_viewer_test(${ARG_NAME}_x3d_xmllint "${fixtures}" FALSE -- bash ${dir}/xmllint_x3d.sh ${ARG_X3D})
  endif()
  foreach(kind X3D WRL)
    if(ARG_${kind})
      string(TOLOWER ${kind} ext)
      _station_viewer_test(${ARG_NAME}_${ext}_xite "${fixtures}" TRUE
        --skip-if-missing ${modules}/x_ite --skip-if-missing ${modules}/puppeteer-core --
        node ${dir}/xite_load.mjs ${ARG_${kind}} ${joint} --shots ${shots})
      _station_viewer_test(${ARG_NAME}_${ext}_view3dscene "${fixtures}" TRUE --
        bash ${dir}/view3dscene.sh ${ARG_${kind}} ${shots}/${ext}_view3dscene.png ${motion})
      if(ARG_VIEW3DSCENE_TIMES)
        set_tests_properties(${ARG_NAME}_${ext}_view3dscene PROPERTIES ENVIRONMENT "VIEW3DSCENE_TIMES=${ARG_VIEW3DSCENE_TIMES}")
      endif()
    endif()
  endforeach()
  if(ARG_GLB)
    _station_viewer_test(${ARG_NAME}_glb_validator "${fixtures}" FALSE
      --skip-if-missing ${modules}/gltf-validator -- node ${dir}/check_gltf.mjs ${ARG_GLB})
    _station_viewer_test(${ARG_NAME}_glb_three "${fixtures}" TRUE
      --skip-if-missing ${modules}/three --skip-if-missing ${modules}/puppeteer-core --
      node ${dir}/three_load.mjs ${ARG_GLB} --shots ${shots})
  endif()
endfunction()
