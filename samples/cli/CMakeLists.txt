find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
# stb from Debian's libstb-dev: the PNG writer is compiled into libstb, stb_easy_font is header-only.
find_path(STB_INCLUDE_DIR stb_image_write.h PATH_SUFFIXES stb REQUIRED)
find_library(STB_LIBRARY stb REQUIRED)
# Animated GIF previews through Debian's giflib (libgif-dev).
find_package(GIF REQUIRED)

add_executable(loopfield_cli
  main.cpp
  canvas.cpp
  cmd_bake.cpp
  cmd_decode.cpp
  cmd_demo.cpp
  cmd_export.cpp
  cmd_info.cpp
  cmd_metrics.cpp
  cmd_preview.cpp
  cmd_sample.cpp
  flame_options.cpp
  flame_pictures.cpp
  gif.cpp
  input.cpp
  interrupt.cpp
  open_asset.cpp
  option_checks.cpp
  plan_report.cpp
  plot.cpp
  preview.cpp
)
set_target_properties(loopfield_cli PROPERTIES OUTPUT_NAME loopfield)
target_include_directories(loopfield_cli SYSTEM PRIVATE ${STB_INCLUDE_DIR})
target_link_libraries(loopfield_cli PRIVATE loopfield::bake loopfield::flame loopfield::io loopfield::plume CLI11::CLI11
  nlohmann_json::nlohmann_json ${STB_LIBRARY} GIF::GIF)
# export --format vdb and .vdb input, when the optional OpenVDB part is built.
if(TARGET loopfield::vdb)
  target_link_libraries(loopfield_cli PRIVATE loopfield::vdb)
endif()
loopfield_warnings(loopfield_cli)
install(TARGETS loopfield_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
