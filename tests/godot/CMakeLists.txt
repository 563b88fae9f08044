# The Godot addon inside the real engine: godot.headless runs Godot 3's headless build on the addon
# and compares its samples with the C ABI's bit for bit. Skipped (ctest's skip code 77) when Godot
# is not installed; not built when the addon is not (no GDNative headers).
if(NOT TARGET loopfield_godot)
  return()
endif()
add_executable(loopfield_godot_harness harness.c)
target_link_libraries(loopfield_godot_harness PRIVATE loopfield::capi)
set_target_properties(loopfield_godot_harness PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON)
add_dependencies(loopfield_godot_harness loopfield_godot)
add_test(NAME godot.headless
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_headless.sh $<TARGET_FILE:loopfield_godot_harness>
          ${LOOPFIELD_GODOT_PROJECT}/addons/loopfield ${CMAKE_CURRENT_SOURCE_DIR}/project
          ${CMAKE_CURRENT_BINARY_DIR}/headless ${PROJECT_SOURCE_DIR}/tests/field/data/smooth_v1_3.lfld)
set_tests_properties(godot.headless PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 200)
if(TARGET loopfield_cli)
  add_test(NAME godot.render
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_render.sh $<TARGET_FILE:loopfield_cli> ${LOOPFIELD_GODOT_PROJECT}/addons/loopfield
            ${PROJECT_SOURCE_DIR}/samples/godot/demo ${CMAKE_CURRENT_SOURCE_DIR}/project ${CMAKE_CURRENT_BINARY_DIR}/render)
  set_tests_properties(godot.render PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 240)
endif()
