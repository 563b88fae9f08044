# The plume simulator that makes loopfield's built-in demo input.
find_package(TBB REQUIRED)
find_package(nlohmann_json REQUIRED)

loopfield_add_library(plume SOURCES
  src/advect.cpp
  src/plume.cpp
  src/solver.cpp
)
target_link_libraries(loopfield_plume
  PUBLIC loopfield::bake
  PRIVATE TBB::tbb nlohmann_json::nlohmann_json Threads::Threads)
