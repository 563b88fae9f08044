add_executable(loopfield_io_bench exr_bench.cpp)
target_link_libraries(loopfield_io_bench PRIVATE loopfield::io loopfield::bake)
