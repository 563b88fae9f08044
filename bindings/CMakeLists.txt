# The Python module: package `loopfield` (bindings/loopfield/) around the extension loopfield._loopfield.
set(PYBIND11_FINDPYTHON ON)
find_package(Python 3.8 COMPONENTS Interpreter Development.Module REQUIRED)
find_package(pybind11 2.10 CONFIG REQUIRED)

pybind11_add_module(loopfield_python MODULE src/module.cpp src/arguments.cpp src/bake.cpp src/field.cpp
  src/metrics.cpp)
target_link_libraries(loopfield_python PRIVATE loopfield::bake loopfield::flame loopfield::io)
if(TARGET loopfield::vdb)
  target_sources(loopfield_python PRIVATE src/vdb.cpp)
  target_link_libraries(loopfield_python PRIVATE loopfield::vdb)
endif()
loopfield_warnings(loopfield_python)
if(CMAKE_SYSTEM_NAME STREQUAL "Linux")
  target_link_options(loopfield_python PRIVATE "LINKER:--version-script=${CMAKE_CURRENT_SOURCE_DIR}/src/module.map")
  set_target_properties(loopfield_python PROPERTIES LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/module.map)
endif()

# In the build tree the package is assembled in python/loopfield/, so PYTHONPATH=<build>/python imports it.
set(LOOPFIELD_PYTHON_PACKAGE_DIR ${PROJECT_BINARY_DIR}/python/loopfield)
set_target_properties(loopfield_python PROPERTIES
  OUTPUT_NAME _loopfield
  LIBRARY_OUTPUT_DIRECTORY ${LOOPFIELD_PYTHON_PACKAGE_DIR})
set(LOOPFIELD_PYTHON_FILES __init__.py __init__.pyi _loopfield.pyi py.typed)
foreach(file ${LOOPFIELD_PYTHON_FILES})
  configure_file(loopfield/${file} ${LOOPFIELD_PYTHON_PACKAGE_DIR}/${file} COPYONLY)
endforeach()

if(SKBUILD)
  # The package's Python files come from pyproject.toml's wheel.packages; CMake adds the extension.
  install(TARGETS loopfield_python LIBRARY DESTINATION loopfield)
endif()
