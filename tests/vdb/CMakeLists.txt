# OpenVDB caches: only when the optional part is built (io/vdb found OpenVDB).
if(NOT TARGET loopfield_vdb)
  message(STATUS "tests/vdb skipped: loopfield_vdb is not built (OpenVDB not found or LOOPFIELD_WITH_OPENVDB=OFF)")
  return()
endif()
loopfield_add_gtest(test_vdb
  SOURCES test_vdb.cpp  # one file: OpenVDB headers are slow to compile
  LIBS loopfield::vdb loopfield_vdb_openvdb)
# The kept fuzz inputs, replayed by the tests of the pre-parse check.
target_compile_definitions(test_vdb PRIVATE LOOPFIELD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
