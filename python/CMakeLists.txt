# The Python module `hytrack` (pybind11), built when pybind11 and the Python headers are found.
set(PYBIND11_FINDPYTHON ON)
find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
find_package(pybind11 CONFIG QUIET)
if(NOT Python3_FOUND OR NOT pybind11_FOUND OR NOT TARGET hytrack_report)
  message(STATUS "hytrack Python module: skipped (needs pybind11-dev, python3-dev and HYTRACK_BUILD_APPS)")
  return()
endif()
message(STATUS "hytrack Python module: for ${Python3_EXECUTABLE} (${Python3_VERSION})")

pybind11_add_module(hytrack_python hytrack_module.cc python_law.cc python_callables.cc python_arcs.cc)
set_target_properties(hytrack_python PROPERTIES OUTPUT_NAME hytrack
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
target_link_libraries(hytrack_python PRIVATE hytrack hytrack_report)

if(HYTRACK_BUILD_TESTS)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import pytest, numpy"
                  RESULT_VARIABLE HYTRACK_PYTEST_MISSING OUTPUT_QUIET ERROR_QUIET)
  if(HYTRACK_PYTEST_MISSING)
    message(STATUS "hytrack Python tests: skipped (needs python3-pytest and python3-numpy)")
  else()
    add_test(NAME hytrack_python_pytest
             COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
    set_tests_properties(hytrack_python_pytest PROPERTIES
      ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;HYTRACK_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
  endif()
endif()
