# The command-line tool end to end (bake, dry run, sample, metrics, preview, demo), run as a user would.
if(TARGET loopfield_cli)
  find_package(nlohmann_json REQUIRED)
  find_package(GIF REQUIRED)  # the previews' GIFs, read back
  loopfield_add_gtest(loopfield_cli_tests SOURCES cli_bake_test.cpp cli_info_test.cpp cli_inspect_test.cpp
    cli_usage_test.cpp demo_test.cpp preview_test.cpp
    LIBS loopfield::io nlohmann_json::nlohmann_json GIF::GIF)
  target_compile_definitions(loopfield_cli_tests PRIVATE LOOPFIELD_CLI="$<TARGET_FILE:loopfield_cli>"
    LOOPFIELD_FIELD_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/../field/data")
  add_dependencies(loopfield_cli_tests loopfield_cli)
  # info on VDB caches, when the tool reads them.
  if(TARGET loopfield::vdb)
    target_compile_definitions(loopfield_cli_tests PRIVATE LOOPFIELD_CLI_READS_VDB)
    target_link_libraries(loopfield_cli_tests PRIVATE loopfield::vdb)
  endif()
endif()
