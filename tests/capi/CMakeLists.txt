# The C ABI: a C99 test program, and the ABI surface check (headers == exports == C# wrapper; the
# runtime library free of the bake's dependencies).
if(NOT TARGET loopfield_capi)
  return()
endif()

add_executable(loopfield_capi_c_test capi_test.c)
target_link_libraries(loopfield_capi_c_test PRIVATE loopfield::capi_bake m Threads::Threads)
set_target_properties(loopfield_capi_c_test PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(loopfield_capi_c_test PRIVATE $<$<C_COMPILER_ID:GNU,Clang>:-Wall -Wextra -pedantic -Werror>)
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/tmp)
add_test(NAME capi.c_test COMMAND loopfield_capi_c_test ${CMAKE_CURRENT_BINARY_DIR}/tmp)

# Input files through the C ABI: EXR, .fga written by loopfield::io, and Unity's own .vf files.
loopfield_add_gtest(loopfield_capi_input_files_test SOURCES input_files_test.cpp LIBS loopfield::capi_bake loopfield::io)

# Many threads sampling one field while others open and release their own (bounded in time).
loopfield_add_gtest(loopfield_capi_stress_test SOURCES stress_test.cpp LIBS loopfield::capi_bake Threads::Threads)

# The header compiles as C++ too (engines include it from C++).
add_executable(loopfield_capi_cxx_include cxx_include.cpp)
target_link_libraries(loopfield_capi_cxx_include PRIVATE loopfield::capi_bake)
target_compile_definitions(loopfield_capi_cxx_include PRIVATE PROJECT_MAJOR=${PROJECT_VERSION_MAJOR}
  PROJECT_MINOR=${PROJECT_VERSION_MINOR} PROJECT_PATCH=${PROJECT_VERSION_PATCH})
add_test(NAME capi.cxx_include COMMAND loopfield_capi_cxx_include)

find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND AND CMAKE_SYSTEM_NAME STREQUAL "Linux")
  add_test(NAME capi.abi_surface
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_abi.py
            ${PROJECT_SOURCE_DIR}/capi/include/loopfield.h ${PROJECT_SOURCE_DIR}/capi/include/loopfield_bake.h
            $<TARGET_FILE:loopfield_capi> $<TARGET_FILE:loopfield_capi_bake> ${PROJECT_SOURCE_DIR}/samples/unity/Runtime/Core)
endif()

# The engine sample, built and run: the default 10,000 particles for 3 loop periods, twice,
# giving the same checksum (deterministic respawns, deterministic sampling).
if(TARGET loopfield_engine_sample)
  add_test(NAME capi.engine_sample
    COMMAND ${CMAKE_COMMAND} -DSAMPLE=$<TARGET_FILE:loopfield_engine_sample> -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/tmp
            -P ${CMAKE_CURRENT_SOURCE_DIR}/run_engine_sample.cmake)
endif()
