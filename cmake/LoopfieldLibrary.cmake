# loopfield_add_library(NAME [SHARED] SOURCES a.cpp ...)
# A library loopfield_NAME with the alias and export name loopfield::NAME, its public headers in
# the calling folder's include/ (installed to the include directory), and warnings on.
function(loopfield_add_library name)
  cmake_parse_arguments(L "SHARED" "" "SOURCES" ${ARGN})
  set(target loopfield_${name})
  if(L_SHARED)
    add_library(${target} SHARED ${L_SOURCES})
  else()
    add_library(${target} ${L_SOURCES})
  endif()
  add_library(loopfield::${name} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name})
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  loopfield_warnings(${target})
endfunction()

# -Wall -Wextra for GCC and Clang.
function(loopfield_warnings target)
  target_compile_options(${target} PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
endfunction()
