# Benchmarks print ratios against baselines measured in the same run; never bare times.
foreach(area core field flame godot io loops vdb plume capi)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()
