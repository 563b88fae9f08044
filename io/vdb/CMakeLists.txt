# loopfield::vdb — OpenVDB velocity caches in, looped frames out. An optional part
# (LOOPFIELD_WITH_OPENVDB, on by default): when OpenVDB is not found it is skipped.
#
# Debian's FindOpenVDB.cmake asks for Boost.Iostreams with REQUIRED, which would stop
# the whole configure when libboost-iostreams-dev is missing; probe Boost quietly first
# so that a missing dependency only skips this part.
find_package(Boost QUIET COMPONENTS iostreams)
if(Boost_FOUND)
  list(APPEND CMAKE_MODULE_PATH
    "/usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/OpenVDB" "/usr/local/lib/cmake/OpenVDB" "/usr/lib/cmake/OpenVDB")
  # FindOpenVDB.cmake sets BUILD_SHARED_LIBS ON as a side effect; keep the project's choice.
  set(_loopfield_shared_libs "${BUILD_SHARED_LIBS}")
  find_package(OpenVDB QUIET)
  set(BUILD_SHARED_LIBS "${_loopfield_shared_libs}")
endif()
if(NOT TARGET OpenVDB::openvdb)
  message(STATUS "loopfield: OpenVDB not found (needs libopenvdb-dev, libboost-iostreams-dev): "
                 "VDB caches are not built")
  return()
endif()
message(STATUS "loopfield: OpenVDB ${OpenVDB_VERSION} found: VDB caches built (loopfield::vdb)")

loopfield_add_library(vdb SOURCES
  src/vdb_check.cpp
  src/vdb_input.cpp
  src/vdb_read.cpp
  src/vdb_report.cpp
  src/vdb_sequence.cpp
  src/vdb_write.cpp
)
# OpenVDB stays private: the public header is plain C++, so users never compile OpenVDB's headers.
# loopfield::io finds the files of a sequence (find_frame_files), as for every other reader.
target_link_libraries(loopfield_vdb PUBLIC loopfield::bake PRIVATE loopfield::io OpenVDB::openvdb)
target_compile_definitions(loopfield_vdb PUBLIC LOOPFIELD_HAVE_OPENVDB)

# OpenVDB as found here, for tests and benchmarks that inspect files with OpenVDB itself
# (an imported target found in this directory is not visible from tests/ or bench/).
add_library(loopfield_vdb_openvdb INTERFACE)
target_link_libraries(loopfield_vdb_openvdb INTERFACE OpenVDB::openvdb)
