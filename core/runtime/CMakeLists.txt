find_package(zfp REQUIRED)
find_package(zstd REQUIRED)
find_package(ZLIB REQUIRED)
find_package(nlohmann_json REQUIRED)

loopfield_add_library(runtime SOURCES
  src/asset/asset.cpp
  src/atomic_file.cpp
  src/codec/codec.cpp
  src/codec/pred_decode.cpp
  src/codec/pred_kernels.cpp
  src/codec/pred_side_values.cpp
  src/codec/pred_unit_rebuilder.cpp
  src/codec/unit_codec.cpp
  src/codec/zfp_codec.cpp
  src/field/field.cpp
  src/field/sampler.cpp
  src/field/sampler_pool.cpp
  src/grid.cpp
  src/version.cpp
)
# The platform layer (src/platform/file_mapping.hpp): the only sources that call the system's file API.
if(WIN32)
  target_sources(loopfield_runtime PRIVATE src/platform/file_mapping_win32.cpp)
else()
  target_sources(loopfield_runtime PRIVATE src/platform/file_mapping_posix.cpp)
endif()
# Encoder and decoder must round identically wherever the library is built: no FMA contraction
# (core/bake's encoders are built the same way).
set_source_files_properties(src/codec/pred_decode.cpp src/codec/pred_kernels.cpp src/codec/pred_side_values.cpp
  src/codec/pred_unit_rebuilder.cpp src/codec/unit_codec.cpp PROPERTIES COMPILE_OPTIONS "$<$<CXX_COMPILER_ID:GNU,Clang>:-ffp-contract=off>")
# zstd statically: pred uses its experimental API (magicless frames, the block-by-block decoder,
# compressSequences), which zstd.h offers for static linking only; and the library an engine
# ships needs no libzstd beside it.
target_link_libraries(loopfield_runtime PUBLIC glm::glm
  PRIVATE Threads::Threads zfp::zfp zstd::libzstd_static ZLIB::ZLIB nlohmann_json::nlohmann_json)
target_compile_definitions(loopfield_runtime PRIVATE LOOPFIELD_VERSION_STRING="${PROJECT_VERSION}")

# The runtime's private headers (the asset format, unit codecs, parallel loops) for the bake's
# encoders, which write what the runtime reads. Not installed.
add_library(loopfield_runtime_internal INTERFACE)
target_include_directories(loopfield_runtime_internal INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/src>)
