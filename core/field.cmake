# The compressed field: codecs, the field and its sampler, the .lfld asset (issue 4).
find_package(zfp REQUIRED)
find_package(zstd REQUIRED)
find_package(ZLIB REQUIRED)
find_package(nlohmann_json REQUIRED)

set(LOOPFIELD_FIELD_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/src/codec/codec.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/codec/unit_codec.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/codec/pred_codec.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/codec/zfp_codec.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/asset/asset.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/field/field.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/field/encoder.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/field/sampler.cpp
)
target_sources(loopfield_core PRIVATE ${LOOPFIELD_FIELD_SOURCES})
# Encoder and decoder must round identically wherever the library is built: no FMA contraction.
set_source_files_properties(${CMAKE_CURRENT_LIST_DIR}/src/codec/pred_codec.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/codec/unit_codec.cpp
  PROPERTIES COMPILE_OPTIONS "$<$<CXX_COMPILER_ID:GNU,Clang>:-ffp-contract=off>")
target_link_libraries(loopfield_core PRIVATE zfp::zfp zstd::libzstd_shared ZLIB::ZLIB nlohmann_json::nlohmann_json)
