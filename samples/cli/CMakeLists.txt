find_package(CLI11 REQUIRED)

add_executable(loopfield_cli
  main.cpp
  cmd_bake.cpp
  input.cpp
)
set_target_properties(loopfield_cli PROPERTIES OUTPUT_NAME loopfield)
target_link_libraries(loopfield_cli PRIVATE loopfield::core loopfield::io CLI11::CLI11)
target_compile_options(loopfield_cli PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
install(TARGETS loopfield_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
