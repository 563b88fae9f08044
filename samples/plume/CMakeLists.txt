# The plume simulator that makes loopfield's built-in demo input.
find_package(TBB REQUIRED)
find_package(nlohmann_json REQUIRED)

add_library(loopfield_plume
  src/advect.cpp
  src/multigrid.cpp
  src/plume.cpp
  src/pressure.cpp
  src/solver.cpp
)
add_library(loopfield::plume ALIAS loopfield_plume)
target_include_directories(loopfield_plume PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(loopfield_plume
  PUBLIC loopfield::core
  PRIVATE TBB::tbb nlohmann_json::nlohmann_json Threads::Threads)
target_compile_options(loopfield_plume PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
