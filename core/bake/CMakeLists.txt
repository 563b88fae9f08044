loopfield_add_library(bake SOURCES
  src/auto_flowline.cpp
  src/bake.cpp
  src/choose.cpp
  src/codec/pred_encode.cpp
  src/codec/unit_encode.cpp
  src/codec/zfp_encode.cpp
  src/coverage.cpp
  src/encoder.cpp
  src/flowline.cpp
  src/frame_sources.cpp
  src/metrics.cpp
  src/pipeline.cpp
  src/projection/multigrid.cpp
  src/projection/pressure.cpp
  src/projection/projection.cpp
  src/projection/slice_executor.cpp
  src/provenance.cpp
  src/schedule.cpp
)
find_package(nlohmann_json REQUIRED)
find_package(zfp REQUIRED)
find_package(zstd REQUIRED)
# kissfft (the metrics' spatial spectra): Debian ships only the shared float build. Installed
# consumers link it by name, so they need no find_package(kissfft) of their own.
find_package(kissfft CONFIG REQUIRED COMPONENTS SHARED)
target_link_libraries(loopfield_bake PUBLIC loopfield::runtime
  PRIVATE $<BUILD_INTERFACE:loopfield_runtime_internal> Threads::Threads nlohmann_json::nlohmann_json zfp::zfp
  zstd::libzstd_static
  $<BUILD_INTERFACE:kissfft::kissfft-float> $<INSTALL_INTERFACE:kissfft-float>)
target_include_directories(loopfield_bake PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# The encoders round as the runtime's decoders do (see core/runtime/CMakeLists.txt).
set_source_files_properties(src/encoder.cpp src/codec/pred_encode.cpp src/codec/unit_encode.cpp
  src/codec/zfp_encode.cpp PROPERTIES COMPILE_OPTIONS "$<$<CXX_COMPILER_ID:GNU,Clang>:-ffp-contract=off>")
