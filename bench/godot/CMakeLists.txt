# bench_godot.sh's C baseline (the addon itself is samples/godot).
if(TARGET loopfield_godot)
  add_executable(loopfield_godot_capi_rate capi_rate.c)
  target_link_libraries(loopfield_godot_capi_rate PRIVATE loopfield::capi)
  set_target_properties(loopfield_godot_capi_rate PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON)
endif()
