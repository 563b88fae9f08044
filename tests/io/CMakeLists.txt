# loopfield::io — every format's round trip and refusals; real Unity files from ../shared/data/vf.
find_package(OpenEXR REQUIRED)
find_package(TinyGLTF REQUIRED)

loopfield_add_gtest(loopfield_io_tests
  SOURCES frame_files_test.cpp exr_test.cpp engine_formats_test.cpp gltf_test.cpp input_test.cpp points_test.cpp
    streamline_test.cpp
  LIBS loopfield::io OpenEXR::OpenEXR TinyGLTF::TinyGLTF)

# Cross-checks against independent implementations (OpenEXR's Python bindings, pygltflib, numpy):
# tests/io/test_formats_interop.py, run with pytest; it needs the `loopfield` CLI built.

# `loopfield export` end to end (from a baked .lfld), when the CLI is built.
if(TARGET loopfield_cli)
  loopfield_add_gtest(loopfield_io_cli_tests SOURCES cli_export_test.cpp
    LIBS loopfield::io loopfield::bake TinyGLTF::TinyGLTF)
  target_compile_definitions(loopfield_io_cli_tests PRIVATE LOOPFIELD_CLI="$<TARGET_FILE:loopfield_cli>")
  add_dependencies(loopfield_io_cli_tests loopfield_cli)
  # export --format vdb read back (--vdb-tolerance, --vdb-half), when the OpenVDB part is built.
  if(TARGET loopfield::vdb)
    target_link_libraries(loopfield_io_cli_tests PRIVATE loopfield::vdb)
  endif()
endif()
# The kept fuzz inputs, replayed by the tests of the pre-parse header check.
target_compile_definitions(loopfield_io_tests PRIVATE LOOPFIELD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
