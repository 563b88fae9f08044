find_package(ZLIB REQUIRED)
loopfield_add_gtest(loopfield_field_tests
  SOURCES codec_test.cpp sampler_test.cpp asset_test.cpp
  LIBS loopfield::bake ZLIB::ZLIB)
target_include_directories(loopfield_field_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(loopfield_field_tests PRIVATE LOOPFIELD_FIELD_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
loopfield_add_gtest(loopfield_sampler_cache_tests SOURCES sampler_cache_test.cpp LIBS loopfield::bake)

# docs/format.md says what the code does: format version, unit modes, codec values.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME field.format_doc COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_format_doc.py
           ${PROJECT_SOURCE_DIR})
endif()
