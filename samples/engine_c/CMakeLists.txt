# An engine-style C99 sample on the C ABI: advect particles through a baked field.
if(NOT TARGET loopfield_capi)
  return()
endif()
add_executable(loopfield_engine_sample main.c)
target_link_libraries(loopfield_engine_sample PRIVATE loopfield::capi_bake m)
set_target_properties(loopfield_engine_sample PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(loopfield_engine_sample PRIVATE $<$<C_COMPILER_ID:GNU,Clang>:-Wall -Wextra -pedantic>)
