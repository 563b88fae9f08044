# The .NET bindings (samples/unity/Runtime/Core: the assembly Loopfield.dll that Unity, Godot C# and
# tools compile) built with Mono's mcs, and LoopfieldTests.cs run under mono against libloopfield on
# the golden assets of tests/field/data; the package's Unity layer compiled against UnityStubs.cs. Without mcs or mono (Debian: mono-mcs, mono-runtime) the test
# csharp.mono is still registered, and ctest reports it as skipped with the reason.
if(NOT TARGET loopfield_capi)
  return()
endif()

find_program(LOOPFIELD_MCS mcs)
find_program(LOOPFIELD_MONO mono)

set(skip_reason "")
if(NOT LOOPFIELD_MCS OR NOT LOOPFIELD_MONO)
  set(skip_reason "mcs or mono not found (Debian: apt-get install mono-mcs mono-runtime)")
elseif(LOOPFIELD_SANITIZE)
  # mono is not instrumented: the sanitizer runtime would have to come first, and it takes mono's own
  # signals for faults.
  set(skip_reason "a sanitizer build (${LOOPFIELD_SANITIZE}): mono cannot load an instrumented libloopfield")
endif()
if(skip_reason)
  message(STATUS "tests/csharp: ${skip_reason}; csharp.mono will report SKIPPED")
  add_test(NAME csharp.mono COMMAND ${CMAKE_COMMAND} -E echo "csharp.mono SKIPPED: ${skip_reason}")
  set_tests_properties(csharp.mono PROPERTIES SKIP_REGULAR_EXPRESSION "SKIPPED" LABELS csharp)
  return()
endif()

# The header's version, which Native.HeaderVersion must equal.
set(header ${PROJECT_SOURCE_DIR}/capi/include/loopfield.h)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${header})
file(STRINGS ${header} version_lines REGEX "^#define LF_VERSION_(MAJOR|MINOR|PATCH) +[0-9]+")
set(header_version "")
foreach(part MAJOR MINOR PATCH)
  set(value "")
  foreach(line IN LISTS version_lines)
    if(line MATCHES "^#define LF_VERSION_${part} +([0-9]+)")
      set(value ${CMAKE_MATCH_1})
    endif()
  endforeach()
  if(value STREQUAL "")
    message(FATAL_ERROR "tests/csharp: LF_VERSION_${part} not found in ${header}")
  endif()
  list(APPEND header_version ${value})
endforeach()
list(JOIN header_version "." header_version)

file(GLOB csharp_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/samples/unity/Runtime/Core/*.cs)
set(test_source ${CMAKE_CURRENT_SOURCE_DIR}/LoopfieldTests.cs)
set(dll ${CMAKE_CURRENT_BINARY_DIR}/Loopfield.dll)
set(exe ${CMAKE_CURRENT_BINARY_DIR}/LoopfieldTests.exe)
# C# 7.2 is the newest mcs knows (Unity and .NET compile the same files with newer compilers).
set(mcs_flags -langversion:7.2 -unsafe -warn:4 -warnaserror+ -debug)

add_custom_command(OUTPUT ${dll}
  COMMAND ${LOOPFIELD_MCS} ${mcs_flags} -target:library -out:${dll} ${csharp_sources}
  DEPENDS ${csharp_sources}
  COMMENT "mcs: Loopfield.dll (the .NET bindings)"
  VERBATIM)
add_custom_command(OUTPUT ${exe}
  COMMAND ${LOOPFIELD_MCS} ${mcs_flags} -r:${dll} -r:System.Core.dll -out:${exe} ${test_source}
  DEPENDS ${dll} ${test_source}
  COMMENT "mcs: LoopfieldTests.exe"
  VERBATIM)
# The Unity layer and the sample, type-checked against stand-ins of the Unity API they call (no Unity
# here: this catches our own mistakes, not a wrong idea of Unity's signatures).
file(GLOB unity_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/samples/unity/Runtime/Unity/*.cs)
file(GLOB unity_sample_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/samples/unity/Samples~/*/*.cs)
set(unity_stubs ${CMAKE_CURRENT_BINARY_DIR}/UnityStubs.dll)
set(unity_dll ${CMAKE_CURRENT_BINARY_DIR}/Loopfield.Unity.dll)
set(unity_sample_dll ${CMAKE_CURRENT_BINARY_DIR}/Loopfield.UnitySample.dll)
add_custom_command(OUTPUT ${unity_stubs}
  COMMAND ${LOOPFIELD_MCS} -langversion:7.2 -unsafe -target:library -nowarn:649,169,414 -out:${unity_stubs}
          ${CMAKE_CURRENT_SOURCE_DIR}/UnityStubs.cs
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/UnityStubs.cs
  COMMENT "mcs: stand-ins of the Unity API"
  VERBATIM)
add_custom_command(OUTPUT ${unity_dll} ${unity_sample_dll}
  COMMAND ${LOOPFIELD_MCS} ${mcs_flags} -target:library -r:${unity_stubs} -r:${dll} -out:${unity_dll} ${unity_sources}
  COMMAND ${LOOPFIELD_MCS} ${mcs_flags} -target:library -r:${unity_stubs} -r:${dll} -r:${unity_dll}
          -out:${unity_sample_dll} ${unity_sample_sources}
  DEPENDS ${unity_stubs} ${dll} ${unity_sources} ${unity_sample_sources}
  COMMENT "mcs: samples/unity's Unity layer and sample, against the stand-ins"
  VERBATIM)
add_custom_target(loopfield_csharp_test ALL DEPENDS ${exe} ${unity_sample_dll})
add_dependencies(loopfield_csharp_test loopfield_capi)

# mono resolves [DllImport("loopfield")] to libloopfield.so through the loader's search path.
if(WIN32)
  set(library_path_variable PATH)
elseif(APPLE)
  set(library_path_variable DYLD_LIBRARY_PATH)
else()
  set(library_path_variable LD_LIBRARY_PATH)
endif()
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/tmp)
add_test(NAME csharp.mono
  COMMAND ${CMAKE_COMMAND} -E env "${library_path_variable}=$<TARGET_FILE_DIR:loopfield_capi>"
          ${LOOPFIELD_MONO} --debug ${exe}
          ${PROJECT_SOURCE_DIR}/tests/field/data/smooth_v1_3.lfld ${CMAKE_CURRENT_BINARY_DIR}/tmp ${header_version})
set_tests_properties(csharp.mono PROPERTIES LABELS csharp TIMEOUT 300 REQUIRED_FILES ${exe})
