# Real-client checks of exported avatars (issue 3): xmllint + X3D 4.0 schema, X_ITE and three.js in
# headless Chromium, the Khronos glTF validator, Castle view3dscene under Xvfb. The harness proves
# itself here on the reference humanoids and on generated glbs, each check also on a defective file.
# Install the clients with tools/install-viewers.sh; missing clients make the tests skip (exit 77).
include(${CMAKE_CURRENT_SOURCE_DIR}/station_viewer_checks.cmake)

set(viewers ${CMAKE_CURRENT_SOURCE_DIR})
set(modules ${viewers}/node_modules)
set(generated ${CMAKE_CURRENT_BINARY_DIR}/generated)
if(DEFINED ENV{STATION_DATA_DIR})
  set(reference_default $ENV{STATION_DATA_DIR}/../reference)
else()
  set(reference_default ${PROJECT_SOURCE_DIR}/../shared/reference)
endif()
set(STATION_REFERENCE_DIR ${reference_default} CACHE PATH "Shared reference folder (hanim-examples, x3d-schema)")
set(v2 ${STATION_REFERENCE_DIR}/hanim-examples/loa1_v2_skinned.x3d)
set(v11 ${STATION_REFERENCE_DIR}/hanim-examples/loa1_v11_segments.wrl)

# The harness's own pieces: loopback server and MIME types, PNG reader, glTF issue classifier.
_station_viewer_test(viewers_harness_unit "" FALSE -- node --test ${viewers}/harness_test.mjs)

# Fixtures: a tiny skinned two-bone glb and its broken variants; defective copies of the reference x3d.
_station_viewer_test(viewers_make_glb "" FALSE -- node ${viewers}/make_test_glb.mjs ${generated}/glb)
set_tests_properties(viewers_make_glb PROPERTIES FIXTURES_SETUP viewers_glb)
_station_viewer_test(viewers_make_variants "" FALSE --skip-if-missing ${v2} --
  node ${viewers}/make_variants.mjs ${v2} ${generated}/x3d)
set_tests_properties(viewers_make_variants PROPERTIES FIXTURES_SETUP viewers_variants)

# Good files pass every client, through the same function later tests use on the station's exports.
station_viewer_checks(NAME viewers_two_bone GLB ${generated}/glb/two_bone.glb DEPENDS viewers_glb)
if(EXISTS ${v2} AND EXISTS ${v11})
  station_viewer_checks(NAME viewers_loa1_v2 X3D ${v2} JOINT hanim_l_shoulder DEPENDS viewers_variants)
  station_viewer_checks(NAME viewers_loa1_v11 WRL ${v11} JOINT l_shoulder DEPENDS viewers_variants)
else()
  add_test(NAME viewers_reference_humanoids
           COMMAND bash -c "echo 'SKIP: ${STATION_REFERENCE_DIR}/hanim-examples not found at configure time'; exit 77")
  set_tests_properties(viewers_reference_humanoids PROPERTIES LABELS viewers SKIP_RETURN_CODE 77)
endif()

# Each check rejects a defective file, for the right reason.
set(x3d_variant ${generated}/x3d/loa1_v2_skinned)
set(browser_modules --skip-if-missing ${modules}/puppeteer-core)
function(_viewers_reject name fixture gui file text)
  _station_viewer_test(${name} ${fixture} ${gui} --skip-if-missing ${file} --expect-fail --expect-text ${text} ${ARGN})
endfunction()

_viewers_reject(viewers_xmllint_rejects_unknown_attribute viewers_variants FALSE ${x3d_variant}_invalid.x3d
  "stationBogusField" -- bash ${viewers}/xmllint_x3d.sh ${x3d_variant}_invalid.x3d)
_viewers_reject(viewers_xite_rejects_empty_joints viewers_variants TRUE ${x3d_variant}_nojoints.x3d
  "skin did not move" --skip-if-missing ${modules}/x_ite ${browser_modules} --
  node ${viewers}/xite_load.mjs ${x3d_variant}_nojoints.x3d hanim_l_shoulder --shots ${CMAKE_CURRENT_BINARY_DIR}/shots)
_viewers_reject(viewers_xite_rejects_empty_scene viewers_variants TRUE ${x3d_variant}_empty.x3d
  "rendered nothing" --skip-if-missing ${modules}/x_ite ${browser_modules} --
  node ${viewers}/xite_load.mjs ${x3d_variant}_empty.x3d --warmup 3)
_viewers_reject(viewers_view3dscene_rejects_copied_coord viewers_variants TRUE ${x3d_variant}_copycoord.x3d
  "did not move" -- bash ${viewers}/view3dscene.sh ${x3d_variant}_copycoord.x3d
  ${CMAKE_CURRENT_BINARY_DIR}/shots/copycoord_view3dscene.png --require-motion)
_viewers_reject(viewers_view3dscene_rejects_empty_scene viewers_variants TRUE ${x3d_variant}_empty.x3d
  "one flat colour" -- bash ${viewers}/view3dscene.sh ${x3d_variant}_empty.x3d
  ${CMAKE_CURRENT_BINARY_DIR}/shots/empty_view3dscene.png)

set(glb ${generated}/glb)
foreach(case "ibm_count;INVALID_IBM_ACCESSOR_COUNT" "ibm_missing;UNRESOLVED_REFERENCE"
             "joint_index;ACCESSOR_JOINTS_INDEX_OOB" "anim_count;ANIMATION_SAMPLER_OUTPUT_ACCESSOR_INVALID_COUNT")
  list(GET case 0 variant)
  list(GET case 1 code)
  _viewers_reject(viewers_gltf_rejects_${variant} viewers_glb FALSE ${glb}/broken_${variant}.glb ${code}
    --skip-if-missing ${modules}/gltf-validator -- node ${viewers}/check_gltf.mjs ${glb}/broken_${variant}.glb)
endforeach()
_viewers_reject(viewers_gltf_rejects_no_animation viewers_glb FALSE ${glb}/no_animation.glb "has no animation"
  --skip-if-missing ${modules}/gltf-validator -- node ${viewers}/check_gltf.mjs ${glb}/no_animation.glb)
_viewers_reject(viewers_three_rejects_static_skin viewers_glb TRUE ${glb}/static_skin.glb "skin did not move"
  --skip-if-missing ${modules}/three ${browser_modules} -- node ${viewers}/three_load.mjs ${glb}/static_skin.glb)
_viewers_reject(viewers_three_rejects_ibm_missing viewers_glb TRUE ${glb}/broken_ibm_missing.glb
  "GLTFLoader could not load" --skip-if-missing ${modules}/three ${browser_modules} --
  node ${viewers}/three_load.mjs ${glb}/broken_ibm_missing.glb)
_viewers_reject(viewers_three_rejects_no_animation viewers_glb TRUE ${glb}/no_animation.glb "has no animation"
  --skip-if-missing ${modules}/three ${browser_modules} -- node ${viewers}/three_load.mjs ${glb}/no_animation.glb)
