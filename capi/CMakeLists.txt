# The C ABI (capi/include/loopfield.h): a shared library `loopfield` that engines load.
# What the C ABI and the Python module share: frame sources over caller memory, callbacks and
# fields, opening a field file, encoding and metrics over sources, and the sampler pool.
add_library(loopfield_bridge STATIC
  src/sources.cpp
  src/source_pipeline.cpp
  src/sampler_pool.cpp
)
target_include_directories(loopfield_bridge PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/src>)
target_link_libraries(loopfield_bridge PUBLIC loopfield::core)
loopfield_warnings(loopfield_bridge)
set_target_properties(loopfield_bridge PROPERTIES POSITION_INDEPENDENT_CODE ON)

loopfield_add_library(capi SHARED SOURCES
  src/errors.cpp
  src/options.cpp
  src/api_sequence.cpp
  src/api_bake.cpp
  src/api_field.cpp
)
target_link_libraries(loopfield_capi PRIVATE loopfield_bridge loopfield::core loopfield::io)
target_compile_definitions(loopfield_capi PRIVATE LOOPFIELD_CAPI_BUILD)
set_target_properties(loopfield_capi PROPERTIES
  OUTPUT_NAME loopfield
  C_VISIBILITY_PRESET hidden CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
if(NOT SKBUILD)  # a wheel holds one plain libloopfield.so, no version symlinks
  set_target_properties(loopfield_capi PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
endif()
if(CMAKE_SYSTEM_NAME STREQUAL "Linux")
  # Only lf_* stay global (tests/capi checks it with nm); --no-undefined catches a missing symbol at link time.
  set(LOOPFIELD_CAPI_VERSION_SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/src/loopfield.map)
  target_link_options(loopfield_capi PRIVATE "LINKER:--version-script=${LOOPFIELD_CAPI_VERSION_SCRIPT}"
                      "LINKER:--no-undefined")
  set_target_properties(loopfield_capi PROPERTIES LINK_DEPENDS ${LOOPFIELD_CAPI_VERSION_SCRIPT})
endif()

if(SKBUILD)
  # In the Python wheel, beside the module, so ctypes users find the C ABI too.
  install(TARGETS loopfield_capi LIBRARY DESTINATION loopfield)
else()
  # In the project's export set, as loopfield::capi for find_package(loopfield).
  install(TARGETS loopfield_capi EXPORT loopfieldTargets
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
    INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(FILES include/loopfield.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endif()
