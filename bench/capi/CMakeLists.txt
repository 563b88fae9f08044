# Sampling throughput through the C ABI (and, with the module built, through Python) against the C++ API.
if(NOT TARGET loopfield_capi)
  return()
endif()
add_executable(loopfield_capi_bench capi_bench.cpp)
target_link_libraries(loopfield_capi_bench PRIVATE loopfield::capi_bake loopfield::bake)
loopfield_warnings(loopfield_capi_bench)

if(TARGET loopfield_python)
  find_package(Python3 COMPONENTS Interpreter)
  # `cmake --build B --target bench_capi_python`: the C++ and C ABI rows, then Python's, on one asset.
  add_custom_target(bench_capi_python
    COMMAND ${CMAKE_COMMAND} -E env "PYTHONPATH=${PROJECT_BINARY_DIR}/python"
            "LD_LIBRARY_PATH=$<TARGET_FILE_DIR:loopfield_capi>"
            ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/bench_python.py --bench $<TARGET_FILE:loopfield_capi_bench>
    DEPENDS loopfield_capi_bench loopfield_python loopfield_capi
    USES_TERMINAL)
endif()
