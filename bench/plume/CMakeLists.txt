add_executable(bench_plume bench_plume.cpp)
target_link_libraries(bench_plume PRIVATE loopfield::plume)
