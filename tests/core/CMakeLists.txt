find_package(nlohmann_json REQUIRED)
loopfield_add_gtest(loopfield_core_tests
  SOURCES grid_test.cpp flowline_test.cpp schedule_test.cpp bake_test.cpp channels_test.cpp choose_test.cpp metrics_test.cpp
          provenance_test.cpp projection_test.cpp thread_pool_test.cpp flame_test.cpp
  LIBS loopfield::bake loopfield::flame loopfield_runtime_internal nlohmann_json::nlohmann_json)
loopfield_add_gtest(loopfield_npy_tests SOURCES npy_test.cpp LIBS loopfield::io)
