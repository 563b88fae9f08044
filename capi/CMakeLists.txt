# The C ABI, as two shared libraries from one set of sources:
#   libloopfield (target loopfield_capi, header loopfield.h): the runtime an engine ships. Opens,
#     samples and decodes baked assets; links the runtime alone (zstd, zfp, zlib).
#   libloopfield_bake (target loopfield_capi_bake, header loopfield_bake.h too): the runtime and the
#     offline bake (input files, bake, encode, metrics) for editors and tools.

set(LOOPFIELD_CAPI_RUNTIME_SOURCES src/errors.cpp src/options.cpp src/api_field.cpp)
set(LOOPFIELD_CAPI_BAKE_SOURCES src/bake_options.cpp src/api_sequence.cpp src/api_bake.cpp)

# One shared library of the C ABI: only lf_* exported (tests/capi checks it with nm);
# --no-undefined catches a missing symbol at link time.
function(loopfield_capi_library name output)
  loopfield_add_library(${name} SHARED SOURCES ${ARGN})
  set(target loopfield_${name})
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_compile_definitions(${target} PRIVATE LOOPFIELD_CAPI_BUILD)
  set_target_properties(${target} PROPERTIES OUTPUT_NAME ${output}
    C_VISIBILITY_PRESET hidden CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  # Installed, the library looks for the libraries it needs beside itself first (a game ships
  # libzfp beside libloopfield).
  if(APPLE)
    set_target_properties(${target} PROPERTIES INSTALL_RPATH "@loader_path")
  elseif(UNIX)
    set_target_properties(${target} PROPERTIES INSTALL_RPATH "$ORIGIN")
  endif()
  if(NOT SKBUILD)  # a wheel holds plain .so files, no version symlinks
    set_target_properties(${target} PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
  endif()
  if(CMAKE_SYSTEM_NAME STREQUAL "Linux")
    set(map ${CMAKE_CURRENT_SOURCE_DIR}/src/loopfield.map)
    target_link_options(${target} PRIVATE "LINKER:--version-script=${map}" "LINKER:--no-undefined")
    set_target_properties(${target} PROPERTIES LINK_DEPENDS ${map})
  endif()
endfunction()

loopfield_capi_library(capi loopfield ${LOOPFIELD_CAPI_RUNTIME_SOURCES})
target_link_libraries(loopfield_capi PRIVATE loopfield::runtime)

loopfield_capi_library(capi_bake loopfield_bake ${LOOPFIELD_CAPI_RUNTIME_SOURCES} ${LOOPFIELD_CAPI_BAKE_SOURCES})
target_link_libraries(loopfield_capi_bake PRIVATE loopfield::bake loopfield::io)

if(SKBUILD)
  # In the Python wheel, beside the module, so ctypes users find the C ABI too.
  install(TARGETS loopfield_capi loopfield_capi_bake LIBRARY DESTINATION loopfield)
else()
  # In the project's export set, as loopfield::capi and loopfield::capi_bake for find_package(loopfield).
  install(TARGETS loopfield_capi loopfield_capi_bake EXPORT loopfieldTargets
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
    INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(FILES include/loopfield.h include/loopfield_bake.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endif()
