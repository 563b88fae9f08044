# Each public header compiles on its own: it includes what it needs (one translation unit per
# header). Part of the default build, so a header that does not stand alone fails the build.
# The runtime's headers compile against the runtime alone: none of them reaches into the bake.
function(loopfield_header_check name)
  cmake_parse_arguments(H "" "" "DIRS;LIBS" ${ARGN})
  set(units)
  foreach(include_dir ${H_DIRS})
    file(GLOB_RECURSE headers CONFIGURE_DEPENDS RELATIVE ${include_dir} ${include_dir}/*.hpp ${include_dir}/*.h)
    foreach(header ${headers})
      string(MAKE_C_IDENTIFIER ${header} unit)
      set(source ${CMAKE_CURRENT_BINARY_DIR}/${name}/${unit}.cpp)
      file(CONFIGURE OUTPUT ${source} CONTENT "#include <${header}>\n#include <${header}>  // and twice: include guards\n")
      list(APPEND units ${source})
    endforeach()
  endforeach()
  add_library(loopfield_header_check_${name} OBJECT ${units})
  target_link_libraries(loopfield_header_check_${name} PRIVATE ${H_LIBS})
endfunction()

loopfield_header_check(runtime DIRS ${PROJECT_SOURCE_DIR}/core/runtime/include LIBS loopfield::runtime)
loopfield_header_check(bake DIRS ${PROJECT_SOURCE_DIR}/core/bake/include ${PROJECT_SOURCE_DIR}/io/include
  LIBS loopfield::bake loopfield::io)
loopfield_header_check(flame DIRS ${PROJECT_SOURCE_DIR}/core/flame/include LIBS loopfield::flame)
