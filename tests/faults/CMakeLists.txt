# Faults, with nothing lost, and docs/errors.md's bad-input table, each row tested (issue 15): pytest
# with the standard library alone (no NumPy), driving the CLI and, through ctypes, libloopfield_bake.
#   faults.pending_file_unnamed, faults.pending_file_named  the atomic writer's platform layer alone
#   faults.nothing_lost  every writer with a full disk (RLIMIT_FSIZE), bakes killed with SIGKILL at random
#                        instants and stopped with Ctrl-C, stale temporary files, an asset truncated under
#                        an open field (test_nothing_lost.py)
#   faults.bad_input     one case per row of docs/errors.md (test_bad_input.py, bad_inputs.py)
# The Python column of the table is checked when the module is built (-DLOOPFIELD_BUILD_PYTHON=ON) and
# importable with NumPy; otherwise those cases are reported as skipped, with the reason.
if(NOT DEFINED LOOPFIELD_FAULTS_BINARY_DIR)
  set(LOOPFIELD_FAULTS_BINARY_DIR ${CMAKE_CURRENT_BINARY_DIR})
endif()
set(faults_source_dir ${CMAKE_CURRENT_LIST_DIR})

if(WIN32)
  return()  # POSIX signals, rlimits and flock
endif()
file(MAKE_DIRECTORY ${LOOPFIELD_FAULTS_BINARY_DIR}/tmp)

# The atomic writer's platform layer on its own, both ways it creates files: unnamed (O_TMPFILE, as
# the runtime builds it on Linux) and named (-DLOOPFIELD_NO_O_TMPFILE: macOS, Windows, file systems
# without O_TMPFILE). Like tests/platform, it compiles the layer itself.
set(faults_runtime_dir ${PROJECT_SOURCE_DIR}/core/runtime)
foreach(variant unnamed named)
  set(target loopfield_faults_pending_file_${variant})
  add_executable(${target} ${faults_source_dir}/pending_file_test.cpp
    ${faults_runtime_dir}/src/platform/file_mapping_posix.cpp ${faults_runtime_dir}/src/atomic_file.cpp)
  target_include_directories(${target} PRIVATE ${faults_runtime_dir}/include ${faults_runtime_dir}/src)
  if(variant STREQUAL "named")
    target_compile_definitions(${target} PRIVATE LOOPFIELD_NO_O_TMPFILE)
  endif()
  loopfield_warnings(${target})
  add_test(NAME faults.pending_file_${variant}
    COMMAND ${target} ${LOOPFIELD_FAULTS_BINARY_DIR}/tmp/pending_file_${variant})
  set_tests_properties(faults.pending_file_${variant} PROPERTIES LABELS faults)
endforeach()

if(NOT TARGET loopfield_cli OR NOT TARGET loopfield_capi_bake)
  return()  # the CLI and the C ABI are what the tests below drive
endif()
find_package(Python3 COMPONENTS Interpreter)
set(faults_skip "")
if(NOT Python3_Interpreter_FOUND)
  set(faults_skip "no Python 3 interpreter")
else()
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import pytest" RESULT_VARIABLE no_pytest OUTPUT_QUIET ERROR_QUIET)
  if(no_pytest)
    set(faults_skip "pytest missing for ${Python3_EXECUTABLE}")
  endif()
endif()

set(faults_env
  "LOOPFIELD_CLI=$<TARGET_FILE:loopfield_cli>"
  "LOOPFIELD_CAPI_LIBRARY=$<TARGET_FILE:loopfield_capi_bake>"
  "LOOPFIELD_FAULTS_TMP=${LOOPFIELD_FAULTS_BINARY_DIR}/tmp")
if(TARGET loopfield_python)
  list(APPEND faults_env "LOOPFIELD_PYTHON_DIR=${PROJECT_BINARY_DIR}/python")
endif()

foreach(name nothing_lost bad_input)
  if(faults_skip)
    add_test(NAME faults.${name} COMMAND ${CMAKE_COMMAND} -E echo "faults.${name} SKIPPED: ${faults_skip}")
    set_tests_properties(faults.${name} PROPERTIES SKIP_REGULAR_EXPRESSION "SKIPPED" LABELS faults)
    continue()
  endif()
  add_test(NAME faults.${name}
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider -rsx ${faults_source_dir}/test_${name}.py
    WORKING_DIRECTORY ${LOOPFIELD_FAULTS_BINARY_DIR})
  set_tests_properties(faults.${name} PROPERTIES ENVIRONMENT "${faults_env}" LABELS faults TIMEOUT 300)
endforeach()
