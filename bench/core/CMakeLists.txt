add_executable(loopfield_bake_bench bake_bench.cpp)
target_include_directories(loopfield_bake_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/field)
target_link_libraries(loopfield_bake_bench PRIVATE loopfield::bake)
