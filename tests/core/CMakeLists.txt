loopfield_add_gtest(loopfield_core_tests
  SOURCES grid_test.cpp flowline_test.cpp schedule_test.cpp bake_test.cpp metrics_test.cpp
  LIBS loopfield::core)
loopfield_add_gtest(loopfield_npy_tests SOURCES npy_test.cpp LIBS loopfield::io)
if(TARGET loopfield_cli)
  loopfield_add_gtest(loopfield_cli_bake_tests SOURCES cli_bake_test.cpp LIBS loopfield::io)
  target_compile_definitions(loopfield_cli_bake_tests PRIVATE LOOPFIELD_CLI="$<TARGET_FILE:loopfield_cli>")
  add_dependencies(loopfield_cli_bake_tests loopfield_cli)
endif()
