loopfield_add_library(flame SOURCES
  src/emitter.cpp
  src/flame.cpp
  src/record.cpp
  src/render.cpp
)
target_link_libraries(loopfield_flame PUBLIC loopfield::runtime
  PRIVATE loopfield::bake $<BUILD_INTERFACE:loopfield_runtime_internal> Threads::Threads)
