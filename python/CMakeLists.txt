# The kinetune Python module: pybind11 and NumPy from Debian (pybind11-dev,
# python3-dev, python3-numpy), built for the distribution's interpreter /usr/bin/python3 by
# default. The python3 first on PATH can be another interpreter (a pyenv build, say) that does
# not see Debian's NumPy; pass -DPython_EXECUTABLE=... to build for another one. The module
# lands in <build>/python/, so `PYTHONPATH=build/python /usr/bin/python3 -c "import kinetune"`.
# Missing pybind11, Python headers or NumPy: a message, and no module.

if(KINETUNE_SANITIZER)
  # An instrumented extension cannot be loaded by the uninstrumented interpreter.
  message(STATUS "kinetune: sanitizer build; the Python module is not built")
  return()
endif()
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH
      "Interpreter the kinetune Python module is built for")
endif()
find_package(Python 3.8 COMPONENTS Interpreter Development.Module NumPy QUIET)
if(NOT Python_FOUND OR NOT Python_NumPy_FOUND)
  message(STATUS "kinetune: Python ${Python_EXECUTABLE} with its headers and NumPy not found; "
                 "the Python module is not built (Debian: python3-dev python3-numpy)")
  return()
endif()
set(PYBIND11_FINDPYTHON ON)  # use the interpreter found above, not pybind11's own search
find_package(pybind11 2.6 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(STATUS "kinetune: pybind11 not found; the Python module is not built "
                 "(Debian: pybind11-dev)")
  return()
endif()
message(STATUS "kinetune: Python module for ${Python_EXECUTABLE} (Python ${Python_VERSION}, "
               "NumPy ${Python_NumPy_VERSION}, pybind11 ${pybind11_VERSION})")

# The module is a shared object that links the static kinetune libraries, so they are compiled
# position-independent (it changes no result: FMA contraction stays off, see the top level).
get_property(toolbox_rooms GLOBAL PROPERTY KINETUNE_TOOLBOX_ROOMS)
foreach(lib kinetune_models kinetune_solvers kinetune_solvers_ceres kinetune_solvers_ipopt
            kinetune_solvers_pagmo kinetune_toolbox_plant ${toolbox_rooms})
  if(TARGET ${lib})
    get_target_property(lib_type ${lib} TYPE)
    if(lib_type STREQUAL "STATIC_LIBRARY")
      set_target_properties(${lib} PROPERTIES POSITION_INDEPENDENT_CODE ON)
    endif()
  endif()
endforeach()

pybind11_add_module(kinetune_python NO_EXTRAS
  src/module.cc
  src/json_bridge.cc
  src/case_bindings.cc
  src/problem_bindings.cc
  src/python_problem.cc
  src/solver_bindings.cc
  src/simulate_bindings.cc
  src/design_bindings.cc)
target_link_libraries(kinetune_python PRIVATE kinetune::toolbox kinetune_warnings)
set_target_properties(kinetune_python PROPERTIES
  OUTPUT_NAME kinetune
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
# The physics plant (toolbox/plant) when MuJoCo was found: simulate(..., plant=...).
if(TARGET kinetune::toolbox_plant)
  target_link_libraries(kinetune_python PRIVATE kinetune::toolbox_plant)
endif()
# The optional solvers join the module's registry when they were built, as in the CLI.
foreach(adapter ceres ipopt pagmo)
  if(TARGET kinetune::solvers_${adapter})
    target_link_libraries(kinetune_python PRIVATE kinetune::solvers_${adapter})
  endif()
endforeach()

# pytest suites (tests/python) and the Python examples as smoke tests, run by ctest with the
# module of this build and the CLI they are compared with.
if(BUILD_TESTING)
  execute_process(COMMAND ${Python_EXECUTABLE} -c "import pytest"
                  RESULT_VARIABLE pytest_missing OUTPUT_QUIET ERROR_QUIET)
  set(python_test_env
      "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR}"
      "KINETUNE_CLI=$<TARGET_FILE:kinetune>"
      "KINETUNE_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
      "PYTHONDONTWRITEBYTECODE=1")
  if(pytest_missing)
    message(STATUS "kinetune: pytest not found for ${Python_EXECUTABLE}; the Python tests are "
                   "not registered (Debian: python3-pytest)")
  else()
    file(GLOB python_test_files CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/python/test_*.py)
    foreach(test_file ${python_test_files})
      get_filename_component(test_name ${test_file} NAME_WE)
      string(REGEX REPLACE "^test_" "" test_name ${test_name})
      add_test(NAME python.${test_name}
               COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${test_file})
      set_tests_properties(python.${test_name} PROPERTIES
        ENVIRONMENT "${python_test_env}" TIMEOUT 300)
    endforeach()
  endif()
  foreach(example scipy_vs_ceres small_study)
    add_test(NAME python.example.${example}
             COMMAND ${Python_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/python/${example}.py
                     --smoke --output ${CMAKE_CURRENT_BINARY_DIR}/example-${example})
    set_tests_properties(python.example.${example} PROPERTIES
      ENVIRONMENT "${python_test_env}" TIMEOUT 300)
  endforeach()
  # The overhead benchmark, in a few milliseconds, so that it cannot rot (its figure is only
  # meaningful from a full run: python/bench/evaluate_overhead.py).
  add_test(NAME python.bench.evaluate_overhead
           COMMAND ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/bench/evaluate_overhead.py
                   --quick)
  set_tests_properties(python.bench.evaluate_overhead PROPERTIES
    ENVIRONMENT "${python_test_env}" TIMEOUT 120)
endif()
