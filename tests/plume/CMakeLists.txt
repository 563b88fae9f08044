# The plume simulator (samples/plume, built with the samples).
if(NOT TARGET loopfield::plume)
  return()
endif()
find_package(nlohmann_json REQUIRED)
loopfield_add_gtest(loopfield_plume_tests
  SOURCES plume_test.cpp
  LIBS loopfield::plume nlohmann_json::nlohmann_json)
