# The plume simulator's rate (samples/plume, built with the samples).
if(NOT TARGET loopfield::plume)
  return()
endif()
add_executable(bench_plume bench_plume.cpp)
target_link_libraries(bench_plume PRIVATE loopfield::plume)
