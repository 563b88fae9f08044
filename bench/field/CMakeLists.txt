find_package(zfp REQUIRED)
find_package(nlohmann_json REQUIRED)
add_executable(loopfield_field_bench field_bench.cpp)
target_include_directories(loopfield_field_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/field)
target_link_libraries(loopfield_field_bench PRIVATE loopfield::bake loopfield::io zfp::zfp nlohmann_json::nlohmann_json)
target_compile_definitions(loopfield_field_bench PRIVATE
  LOOPFIELD_SZ3_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/sz3_baseline.py")
loopfield_warnings(loopfield_field_bench)
