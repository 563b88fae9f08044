find_package(GTest REQUIRED)
include(GoogleTest)

# Real files made by other tools, read in place (../shared/data beside the repository).
set(LOOPFIELD_SHARED_DATA "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH "Third-party test files")

# loopfield_add_gtest(NAME SOURCES a.cpp ... LIBS lib ...)
function(loopfield_add_gtest name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE GTest::gtest_main ${T_LIBS})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_FUNCTION_LIST_DIR})
  target_compile_definitions(${name} PRIVATE
    LOOPFIELD_SHARED_DATA="${LOOPFIELD_SHARED_DATA}"
    LOOPFIELD_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp")
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/tmp)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

# One folder per area, each with its own CMakeLists.txt.
foreach(area core cli headers field loops io vdb plume capi csharp python install platform faults godot)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()
