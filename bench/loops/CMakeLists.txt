add_executable(loopfield_loops_bench loops_bench.cpp)
target_include_directories(loopfield_loops_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/field)
target_link_libraries(loopfield_loops_bench PRIVATE loopfield::bake loopfield::io loopfield::plume)
loopfield_warnings(loopfield_loops_bench)
