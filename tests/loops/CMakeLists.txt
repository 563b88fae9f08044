# The loop's defaults on every field of the stationary family, the demo plume among them (which
# needs the plume simulator, built with the samples).
if(NOT TARGET loopfield::plume)
  return()
endif()
loopfield_add_gtest(loopfield_family_tests SOURCES family_test.cpp LIBS loopfield::bake loopfield::io loopfield::plume)
target_include_directories(loopfield_family_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/field)
