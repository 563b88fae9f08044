# pytest: the C ABI through ctypes (loaded by name from the loader's path) and, when the
# module is built (-DLOOPFIELD_BUILD_PYTHON=ON), the pybind11 module and its agreement with the C ABI.
if(NOT TARGET loopfield_capi)
  return()
endif()
find_package(Python3 COMPONENTS Interpreter)
if(NOT Python3_Interpreter_FOUND)
  return()
endif()
execute_process(COMMAND ${Python3_EXECUTABLE} -c "import pytest, numpy" RESULT_VARIABLE missing OUTPUT_QUIET ERROR_QUIET)
if(missing)
  message(STATUS "tests/python: pytest or numpy missing for ${Python3_EXECUTABLE}; Python tests not registered")
  return()
endif()

set(env "LD_LIBRARY_PATH=$<TARGET_FILE_DIR:loopfield_capi>")
set(files test_capi_ctypes.py)
if(TARGET loopfield_python)
  list(APPEND env "PYTHONPATH=${PROJECT_BINARY_DIR}/python")
  list(APPEND files test_module.py test_agreement.py test_scripting.py)
endif()
foreach(file ${files})
  get_filename_component(name ${file} NAME_WE)
  add_test(NAME python.${name}
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/${file}
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(python.${name} PROPERTIES ENVIRONMENT "${env}")
endforeach()
