loopfield_add_library(core SOURCES
  src/atomic_file.cpp
  src/auto_flowline.cpp
  src/bake.cpp
  src/choose.cpp
  src/flowline.cpp
  src/grid.cpp
  src/metrics.cpp
  src/pipeline.cpp
  src/provenance.cpp
  src/projection/multigrid.cpp
  src/projection/pressure.cpp
  src/projection/projection.cpp
  src/projection/slice_executor.cpp
  src/schedule.cpp
)
find_package(nlohmann_json REQUIRED)
# kissfft (the metrics' spatial spectra): Debian ships only the shared float build. Installed
# consumers link it by name, so they need no find_package(kissfft) of their own.
find_package(kissfft CONFIG REQUIRED COMPONENTS SHARED)
target_link_libraries(loopfield_core PUBLIC glm::glm PRIVATE Threads::Threads nlohmann_json::nlohmann_json
  $<BUILD_INTERFACE:kissfft::kissfft-float> $<INSTALL_INTERFACE:kissfft-float>)
target_compile_definitions(loopfield_core PRIVATE LOOPFIELD_VERSION_STRING="${PROJECT_VERSION}")
set_target_properties(loopfield_core PROPERTIES OUTPUT_NAME loopfield_core
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})

# The compressed field: codecs, the field and its sampler, the .lfld asset.
include(${CMAKE_CURRENT_SOURCE_DIR}/field.cmake)
