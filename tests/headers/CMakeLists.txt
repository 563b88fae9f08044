# Each public header compiles on its own: it includes what it needs (one translation unit per
# header). Part of the default build, so a header that does not stand alone fails the build.
set(header_units)
foreach(include_dir ${PROJECT_SOURCE_DIR}/core/include ${PROJECT_SOURCE_DIR}/io/include)
  file(GLOB_RECURSE headers CONFIGURE_DEPENDS RELATIVE ${include_dir} ${include_dir}/*.hpp ${include_dir}/*.h)
  foreach(header ${headers})
    string(MAKE_C_IDENTIFIER ${header} unit)
    set(source ${CMAKE_CURRENT_BINARY_DIR}/${unit}.cpp)
    file(CONFIGURE OUTPUT ${source} CONTENT "#include <${header}>\n#include <${header}>  // and twice: include guards\n")
    list(APPEND header_units ${source})
  endforeach()
endforeach()
add_library(loopfield_header_check OBJECT ${header_units})
target_link_libraries(loopfield_header_check PRIVATE loopfield::core loopfield::io)
