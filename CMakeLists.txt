cmake_minimum_required(VERSION 3.20)
project(loopfield VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Seamlessly looping 3D velocity fields, baked by the staggered flow-line method")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(LOOPFIELD_BUILD_TESTS "Build the tests" ON)
option(LOOPFIELD_BUILD_SAMPLES "Build the command-line tool and samples" ON)
option(LOOPFIELD_BUILD_BENCHMARKS "Build the benchmarks" ON)
option(LOOPFIELD_BUILD_PYTHON "Build the Python module" OFF)
option(LOOPFIELD_WITH_OPENVDB "Read and write OpenVDB caches (on when OpenVDB is found)" ON)
option(LOOPFIELD_FUZZ "Build the libFuzzer targets (Clang only; a build of its own: scripts/fuzz.sh)" OFF)
set(LOOPFIELD_SANITIZE "" CACHE STRING
    "Sanitizers for every target, as -fsanitize takes them: address,undefined or thread (a build of its own: scripts/sanitize.sh)")
if(LOOPFIELD_SANITIZE)
  # A report stops the program, as a crash would: a test cannot pass past one.
  add_compile_options(-fsanitize=${LOOPFIELD_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=${LOOPFIELD_SANITIZE})
endif()

find_package(glm REQUIRED)
find_package(Threads REQUIRED)

include(GNUInstallDirs)
include(cmake/LoopfieldLibrary.cmake)

add_subdirectory(core)
add_subdirectory(io)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/capi/CMakeLists.txt)
  add_subdirectory(capi)
endif()
if(LOOPFIELD_BUILD_PYTHON AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bindings/CMakeLists.txt)
  add_subdirectory(bindings)
endif()
if(LOOPFIELD_BUILD_SAMPLES)
  add_subdirectory(samples)
endif()
if(LOOPFIELD_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(LOOPFIELD_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(LOOPFIELD_FUZZ)
  enable_testing()
  add_subdirectory(tests/fuzz)
endif()

# Installation: find_package(loopfield) gives the C++ libraries loopfield::runtime, ::bake, ::flame, ::io and
# ::vdb (when built), and the C ABI's two shared libraries, loopfield::capi (libloopfield, the
# runtime) and loopfield::capi_bake (libloopfield_bake, runtime and bake). The Python wheel installs
# only its module and the two shared libraries beside it (SKBUILD).
if(NOT SKBUILD)
  include(CMakePackageConfigHelpers)
  set(LOOPFIELD_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/loopfield)
  set(installed_libraries loopfield_runtime loopfield_bake loopfield_flame loopfield_io)
  install(DIRECTORY core/runtime/include/ core/bake/include/ core/flame/include/ io/include/
    DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  set(LOOPFIELD_WITH_VDB_TARGET OFF)
  if(TARGET loopfield_vdb)
    list(APPEND installed_libraries loopfield_vdb)
    install(DIRECTORY io/vdb/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
    set(LOOPFIELD_WITH_VDB_TARGET ON)
  endif()
  install(TARGETS ${installed_libraries} EXPORT loopfieldTargets
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT loopfieldTargets NAMESPACE loopfield:: DESTINATION ${LOOPFIELD_INSTALL_CMAKEDIR})
  configure_package_config_file(cmake/loopfieldConfig.cmake.in
    ${CMAKE_CURRENT_BINARY_DIR}/loopfieldConfig.cmake INSTALL_DESTINATION ${LOOPFIELD_INSTALL_CMAKEDIR})
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/loopfieldConfigVersion.cmake
    COMPATIBILITY SameMajorVersion)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/loopfieldConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/loopfieldConfigVersion.cmake
    DESTINATION ${LOOPFIELD_INSTALL_CMAKEDIR})
endif()
