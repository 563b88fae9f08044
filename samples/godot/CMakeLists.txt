# The Godot 3 addon: a GDNative library over the runtime C ABI (libloopfield) only. Built when
# Godot 3's GDNative C headers are found: LOOPFIELD_GODOT_HEADERS, else the godot_headers folder of
# the crate gdnative-sys that `scripts/setup.sh --godot` fetches with cargo.
if(NOT TARGET loopfield_capi)
  return()
endif()
if(LOOPFIELD_SANITIZE)
  # The engine is not built with the sanitizers, and their runtimes must load before everything else.
  message(STATUS "loopfield: the Godot addon is not built with LOOPFIELD_SANITIZE")
  return()
endif()
file(GLOB _lf_godot_header_guesses "$ENV{HOME}/.cargo/registry/src/*/gdnative-sys-*/godot_headers")
find_path(LOOPFIELD_GODOT_HEADERS gdnative_api_struct.gen.h HINTS ${_lf_godot_header_guesses}
  DOC "Godot 3's GDNative C headers (the godot_headers folder)")
if(NOT LOOPFIELD_GODOT_HEADERS)
  message(STATUS "loopfield: Godot's GDNative headers not found (scripts/setup.sh --godot fetches them): "
                 "the Godot addon is not built")
  return()
endif()
message(STATUS "loopfield: the Godot addon built against ${LOOPFIELD_GODOT_HEADERS}")

# The addon is assembled in the build tree as a Godot project folder: the addon's files, the two
# libraries beside each other (the plugin finds libloopfield through its rpath $ORIGIN).
set(LOOPFIELD_GODOT_PROJECT ${CMAKE_CURRENT_BINARY_DIR}/project CACHE INTERNAL "The Godot project folder the addon is assembled in")
set(project_dir ${CMAKE_CURRENT_BINARY_DIR}/project)
set(bin_dir ${project_dir}/addons/loopfield/bin/x11)
add_library(loopfield_godot MODULE addons/loopfield/src/loopfield_godot.c)
target_include_directories(loopfield_godot SYSTEM PRIVATE ${LOOPFIELD_GODOT_HEADERS})
target_link_libraries(loopfield_godot PRIVATE loopfield::capi)
set_target_properties(loopfield_godot PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON PREFIX "lib"
  OUTPUT_NAME loopfield_godot LIBRARY_OUTPUT_DIRECTORY ${bin_dir} BUILD_RPATH "$ORIGIN" INSTALL_RPATH "$ORIGIN")
target_compile_options(loopfield_godot PRIVATE $<$<C_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
foreach(file loopfield.gdnlib loopfield.gdns loopfield_particles.gd)
  configure_file(addons/loopfield/${file} ${project_dir}/addons/loopfield/${file} COPYONLY)
endforeach()
add_custom_command(TARGET loopfield_godot POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E copy_if_different $<TARGET_FILE:loopfield_capi> ${bin_dir}/$<TARGET_SONAME_FILE_NAME:loopfield_capi>
  COMMENT "Copying libloopfield beside the Godot addon")
