# loopfield::io — file formats at the edges. The algorithm in core/ never sees a file.
find_package(OpenEXR REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(nlohmann_json REQUIRED)

loopfield_add_library(io SOURCES
  src/npy.cpp
  src/points.cpp
  src/frame_files.cpp
  src/exr.cpp
  src/exr_check.cpp
  src/box_frame.cpp
  src/engine_formats.cpp
  src/file_source.cpp
  src/gltf_flowline.cpp
  src/gltf_scene.cpp
  src/input.cpp
  src/streamline.cpp
)
target_link_libraries(loopfield_io PUBLIC loopfield::bake
  PRIVATE OpenEXR::OpenEXR TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json)

# OpenVDB caches: an optional part with its own switch (LOOPFIELD_WITH_OPENVDB).
if(LOOPFIELD_WITH_OPENVDB AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/vdb/CMakeLists.txt)
  add_subdirectory(vdb)
endif()
