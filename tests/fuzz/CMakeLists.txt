# libFuzzer targets: every reader of outside bytes must succeed or throw loopfield::Error.
# Anything else (another exception, a crash, an ASan/UBSan report, a leak, a huge allocation
# sized by the input, a hang) is a bug. See README.md here.
#
# Included from the top level by
#   option(LOOPFIELD_FUZZ "Build the libFuzzer targets (Clang only; a build of its own)" OFF)
#   if(LOOPFIELD_FUZZ)
#     enable_testing()
#     add_subdirectory(tests/fuzz)
#   endif()
# and configured as a build of its own (the libraries themselves are instrumented):
#   cmake -S . -B build-fuzz -G Ninja -DLOOPFIELD_FUZZ=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo \
#     -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 \
#     -DLOOPFIELD_BUILD_TESTS=OFF -DLOOPFIELD_BUILD_SAMPLES=OFF -DLOOPFIELD_BUILD_BENCHMARKS=OFF
#   cmake --build build-fuzz
#   ctest --test-dir build-fuzz -L regression   # every seed and kept crash input, once (seconds)
#   ctest --test-dir build-fuzz -L fuzz         # each target fuzzed for LOOPFIELD_FUZZ_SECONDS
cmake_minimum_required(VERSION 3.20)

if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "tests/fuzz: libFuzzer needs Clang (found ${CMAKE_CXX_COMPILER_ID} "
    "${CMAKE_CXX_COMPILER_VERSION}). Configure a build of its own with "
    "-DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 (Debian: clang-14 libclang-rt-14-dev libomp-14-dev).")
endif()
foreach(_lf_option LOOPFIELD_BUILD_TESTS LOOPFIELD_BUILD_SAMPLES LOOPFIELD_BUILD_BENCHMARKS LOOPFIELD_BUILD_PYTHON)
  if(${_lf_option})
    message(FATAL_ERROR "tests/fuzz: the fuzz build instruments the libraries for ASan, UBSan and coverage; "
      "other consumers would not link. Configure it as a build of its own with -D${_lf_option}=OFF "
      "(and LOOPFIELD_BUILD_TESTS, _SAMPLES, _BENCHMARKS, _PYTHON all OFF).")
  endif()
endforeach()
foreach(_lf_target loopfield_runtime loopfield_bake loopfield_io)
  if(NOT TARGET ${_lf_target})
    message(FATAL_ERROR "tests/fuzz: target ${_lf_target} is missing: add tests/fuzz after core/ and io/")
  endif()
endforeach()

set(CMAKE_CXX_STANDARD 17)  # as the top level (also when this folder is added from a wrapper project)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
get_filename_component(LOOPFIELD_FUZZ_ROOT "${CMAKE_CURRENT_LIST_DIR}/../.." ABSOLUTE)
set(LOOPFIELD_FUZZ_SECONDS 60 CACHE STRING "Length of each bounded fuzz run (ctest label fuzz), in seconds")

# The instrumentation. UBSan does not recover: the first report stops the run, as a crash does.
# sanitizer_ignore.txt: third-party header code inlined into ours (oneTBB) with its own UB.
set(LOOPFIELD_FUZZ_COMPILE_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=undefined
    -fsanitize-ignorelist=${CMAKE_CURRENT_LIST_DIR}/sanitizer_ignore.txt -fno-omit-frame-pointer -g)
set(LOOPFIELD_FUZZ_LINK_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=undefined)

# The libraries the readers live in get the same sanitizers plus coverage (fuzzer-no-link),
# so that libFuzzer sees their branches. The shared C ABI libraries (loopfield_capi, _bake) cannot be
# linked with a static sanitizer runtime (their --no-undefined): the C ABI target builds the
# same sources into a static library of its own instead, and the shared ones are left out.
foreach(_lf_target loopfield_runtime loopfield_bake loopfield_io loopfield_vdb)
  if(TARGET ${_lf_target})
    target_compile_options(${_lf_target} PRIVATE ${LOOPFIELD_FUZZ_COMPILE_FLAGS} -fsanitize=fuzzer-no-link)
    target_link_options(${_lf_target} INTERFACE ${LOOPFIELD_FUZZ_LINK_FLAGS})
  endif()
endforeach()
foreach(_lf_target loopfield_capi loopfield_capi_bake)
  if(TARGET ${_lf_target})
    set_target_properties(${_lf_target} PROPERTIES EXCLUDE_FROM_ALL ON)
  endif()
endforeach()

find_package(ZLIB REQUIRED)  # crc32, for the .lfld mutator that repairs checksums

set(LOOPFIELD_FUZZ_SEEDS ${CMAKE_CURRENT_BINARY_DIR}/seeds)
set(LOOPFIELD_FUZZ_REGRESSIONS ${CMAKE_CURRENT_SOURCE_DIR}/regressions)
set(LOOPFIELD_FUZZ_KEPT ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
set(LOOPFIELD_FUZZ_TARGETS "")

# loopfield_add_fuzzer(NAME SOURCES a.cpp ... LIBS lib ... [DICT file.dict] [CORPORA dir ...]
#                      [ARGS -flag ...] [FUZZ_LABEL label])
# Builds fuzz_NAME, a libFuzzer binary, and adds two tests:
#   fuzz_NAME_regression  (label regression): runs every seed (seeds/NAME from make_seeds, any
#                         CORPORA) and every kept crash input (regressions/NAME/) once;
#   fuzz_NAME             (label fuzz, or FUZZ_LABEL): fuzzes for LOOPFIELD_FUZZ_SECONDS from those inputs, new
#                         inputs going to corpus/NAME/ in the build tree, crashes to artifacts/NAME/.
function(loopfield_add_fuzzer name)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "loopfield_add_fuzzer(${name}): libFuzzer needs Clang, not ${CMAKE_CXX_COMPILER_ID}")
  endif()
  cmake_parse_arguments(F "" "DICT;FUZZ_LABEL" "SOURCES;LIBS;CORPORA;ARGS" ${ARGN})
  if(NOT F_FUZZ_LABEL)
    set(F_FUZZ_LABEL fuzz)
  endif()
  set(target fuzz_${name})
  add_executable(${target} ${F_SOURCES})
  target_compile_options(${target} PRIVATE ${LOOPFIELD_FUZZ_COMPILE_FLAGS} -fsanitize=fuzzer)
  target_link_options(${target} PRIVATE ${LOOPFIELD_FUZZ_LINK_FLAGS} -fsanitize=fuzzer)
  target_link_libraries(${target} PRIVATE ${F_LIBS})
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_FUNCTION_LIST_DIR})
  loopfield_warnings(${target})
  add_dependencies(${target} fuzz_seeds)

  set(corpora ${LOOPFIELD_FUZZ_SEEDS}/${name} ${F_CORPORA})
  # The corpus kept in the repository (minimized from earlier runs), so each run starts where the
  # last one that was kept ended; new inputs go to the build tree's corpus, never here.
  if(EXISTS ${LOOPFIELD_FUZZ_KEPT}/${name})
    list(APPEND corpora ${LOOPFIELD_FUZZ_KEPT}/${name})
  endif()
  if(EXISTS ${LOOPFIELD_FUZZ_REGRESSIONS}/${name})
    list(APPEND corpora ${LOOPFIELD_FUZZ_REGRESSIONS}/${name})
  endif()
  set(options ${F_ARGS})
  if(F_DICT)
    list(APPEND options -dict=${CMAKE_CURRENT_FUNCTION_LIST_DIR}/dicts/${F_DICT})
  endif()
  # ASan: a reader must not ask for memory the input cannot back; libFuzzer's malloc limit
  # (default = rss limit, 2 GiB) reports such a request as a crash with its stack.
  set(env "ASAN_OPTIONS=abort_on_error=1:detect_leaks=1:allocator_may_return_null=0:handle_abort=1"
          "UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1"
          "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_FUNCTION_LIST_DIR}/lsan.supp:print_suppressions=0")
  set(work ${CMAKE_CURRENT_BINARY_DIR})
  file(MAKE_DIRECTORY ${work}/corpus/${name} ${work}/artifacts/${name})
  # No -max_len here: a kept input longer than the fuzz runs' limit must run whole.
  add_test(NAME ${target}_regression COMMAND ${target} -runs=0 -artifact_prefix=${work}/artifacts/${name}/
           ${corpora})
  set_tests_properties(${target}_regression PROPERTIES LABELS regression TIMEOUT 300 ENVIRONMENT "${env}")

  add_test(NAME ${target} COMMAND ${target} -max_total_time=${LOOPFIELD_FUZZ_SECONDS} -timeout=25
           -print_final_stats=1 -artifact_prefix=${work}/artifacts/${name}/ ${options}
           ${work}/corpus/${name} ${corpora})
  math(EXPR timeout "${LOOPFIELD_FUZZ_SECONDS} + 180")
  set_tests_properties(${target} PROPERTIES LABELS ${F_FUZZ_LABEL} TIMEOUT ${timeout} ENVIRONMENT "${env}"
                       WORKING_DIRECTORY ${work})
  set(LOOPFIELD_FUZZ_TARGETS ${LOOPFIELD_FUZZ_TARGETS} ${target} PARENT_SCOPE)
endfunction()

# The seed generator: small valid files from the project's own writers, one folder per target.
add_executable(fuzz_make_seeds make_seeds.cpp)
target_link_libraries(fuzz_make_seeds PRIVATE loopfield::bake loopfield::io $<TARGET_NAME_IF_EXISTS:loopfield_vdb>)
target_link_options(fuzz_make_seeds PRIVATE ${LOOPFIELD_FUZZ_LINK_FLAGS})
loopfield_warnings(fuzz_make_seeds)
add_custom_command(OUTPUT ${LOOPFIELD_FUZZ_SEEDS}/.stamp
  COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=0 $<TARGET_FILE:fuzz_make_seeds> ${LOOPFIELD_FUZZ_SEEDS}
  COMMAND ${CMAKE_COMMAND} -E touch ${LOOPFIELD_FUZZ_SEEDS}/.stamp
  DEPENDS fuzz_make_seeds
  COMMENT "Writing the fuzz seed corpora to ${LOOPFIELD_FUZZ_SEEDS}")
add_custom_target(fuzz_seeds ALL DEPENDS ${LOOPFIELD_FUZZ_SEEDS}/.stamp)

# The .lfld files of every format version the tests keep (1.0 to 1.3: pred unit modes 0, 3, 4, 5).
set(lfld_versions ${LOOPFIELD_FUZZ_ROOT}/tests/field/data)

loopfield_add_fuzzer(lfld SOURCES fuzz_lfld.cpp LIBS loopfield::bake ZLIB::ZLIB
  DICT lfld.dict CORPORA ${lfld_versions} ARGS -max_len=32768)
loopfield_add_fuzzer(npy SOURCES fuzz_npy.cpp LIBS loopfield::io DICT npy.dict ARGS -max_len=8192)
# The readers that hand a file to a third-party parser (OpenEXR, OpenVDB) check its sizes first
# (docs/errors.md, "What reading asks for"): no allocation may pass 256 MiB for a 16 KiB input.
loopfield_add_fuzzer(exr SOURCES fuzz_exr.cpp LIBS loopfield::io DICT exr.dict ARGS -max_len=16384 -malloc_limit_mb=256)
loopfield_add_fuzzer(gltf SOURCES fuzz_gltf.cpp LIBS loopfield::io DICT gltf.dict ARGS -max_len=16384)
loopfield_add_fuzzer(vf SOURCES fuzz_vf.cpp LIBS loopfield::io DICT vf.dict ARGS -max_len=8192)
loopfield_add_fuzzer(fga SOURCES fuzz_fga.cpp LIBS loopfield::io DICT fga.dict ARGS -max_len=8192)
loopfield_add_fuzzer(options SOURCES fuzz_options.cpp
  LIBS loopfield::bake $<TARGET_NAME_IF_EXISTS:loopfield_vdb> DICT options.dict ARGS -max_len=1024)
if(TARGET loopfield_vdb)
  # OpenVDB 10.0 allocates what a file claims before it reads it; io/vdb/src/vdb_check.cpp checks
  # every such size first, so this target is fuzzed as every other.
  loopfield_add_fuzzer(vdb SOURCES fuzz_vdb.cpp LIBS loopfield_vdb loopfield::io DICT vdb.dict ARGS -max_len=16384
    -malloc_limit_mb=256)
endif()

# The C ABI (all of it: libloopfield_bake's sources), from a static build of its own (see above).
if(TARGET loopfield_capi_bake)
  get_target_property(capi_sources loopfield_capi_bake SOURCES)
  get_target_property(capi_dir loopfield_capi_bake SOURCE_DIR)
  set(capi_paths "")
  foreach(s IN LISTS capi_sources)
    if(IS_ABSOLUTE "${s}")
      list(APPEND capi_paths "${s}")
    else()
      list(APPEND capi_paths "${capi_dir}/${s}")
    endif()
  endforeach()
  add_library(loopfield_fuzz_capi STATIC ${capi_paths})
  target_include_directories(loopfield_fuzz_capi PUBLIC ${capi_dir}/include)
  target_compile_definitions(loopfield_fuzz_capi PRIVATE LOOPFIELD_CAPI_BUILD)
  target_compile_options(loopfield_fuzz_capi PRIVATE ${LOOPFIELD_FUZZ_COMPILE_FLAGS} -fsanitize=fuzzer-no-link)
  target_link_libraries(loopfield_fuzz_capi PUBLIC loopfield::bake loopfield::io)
  loopfield_add_fuzzer(capi SOURCES fuzz_capi.cpp LIBS loopfield_fuzz_capi ZLIB::ZLIB
    DICT lfld.dict CORPORA ${lfld_versions} ARGS -max_len=32768)
endif()

add_custom_target(fuzzers DEPENDS ${LOOPFIELD_FUZZ_TARGETS} fuzz_seeds)
message(STATUS "loopfield: fuzz targets ${LOOPFIELD_FUZZ_TARGETS}")
