add_executable(loopfield_flame_bench flame_bench.cpp)
target_include_directories(loopfield_flame_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/field)
target_link_libraries(loopfield_flame_bench PRIVATE loopfield::bake loopfield::flame loopfield::io)
loopfield_warnings(loopfield_flame_bench)
