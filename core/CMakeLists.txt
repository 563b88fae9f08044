loopfield_add_library(core SOURCES
  src/atomic_file.cpp
  src/bake.cpp
  src/flowline.cpp
  src/grid.cpp
  src/metrics.cpp
  src/pipeline.cpp
  src/schedule.cpp
)
find_package(nlohmann_json REQUIRED)
target_link_libraries(loopfield_core PUBLIC glm::glm PRIVATE Threads::Threads nlohmann_json::nlohmann_json)
target_compile_definitions(loopfield_core PRIVATE LOOPFIELD_VERSION_STRING="${PROJECT_VERSION}")
set_target_properties(loopfield_core PROPERTIES OUTPUT_NAME loopfield_core
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})

# The compressed field: codecs, the field and its sampler, the .lfld asset.
include(${CMAKE_CURRENT_SOURCE_DIR}/field.cmake)
