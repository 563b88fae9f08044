# The runtime's platform layer, tested without a test framework (the same program is built for
# Windows by scripts/windows_check.sh). It compiles the layer's sources itself, with the atomic
# file writer on top, so it needs nothing but a C++17 compiler.
set(runtime_dir ${PROJECT_SOURCE_DIR}/core/runtime)
if(WIN32)
  set(platform_source ${runtime_dir}/src/platform/file_mapping_win32.cpp)
else()
  set(platform_source ${runtime_dir}/src/platform/file_mapping_posix.cpp)
endif()
add_executable(loopfield_platform_test platform_test.cpp ${platform_source} ${runtime_dir}/src/atomic_file.cpp)
target_include_directories(loopfield_platform_test PRIVATE ${runtime_dir}/include ${runtime_dir}/src)
loopfield_warnings(loopfield_platform_test)
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/tmp)
add_test(NAME platform COMMAND loopfield_platform_test ${CMAKE_CURRENT_BINARY_DIR}/tmp/platform)

# The same layer and test built for Windows x64 with MinGW-w64 and run under wine64, and the C
# headers compiled as C99 by MinGW's gcc. Skipped (77) when the cross compiler or wine is missing.
if(NOT WIN32)
  add_test(NAME platform_windows_check
    COMMAND ${PROJECT_SOURCE_DIR}/scripts/windows_check.sh --out ${CMAKE_CURRENT_BINARY_DIR}/windows)
  set_tests_properties(platform_windows_check PROPERTIES
    SKIP_RETURN_CODE 77
    TIMEOUT 600
    LABELS "windows;slow")
endif()
