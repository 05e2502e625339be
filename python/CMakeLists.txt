# The optional Python module `frlq` (pybind11 from Debian: pybind11-dev, python3-dev).
# Built into <build>/python/ (importable with PYTHONPATH=<build>/python) and installed into
# ${FRLQ_PYTHON_INSTALL_DIR} (default lib/python3/dist-packages, Debian's layout).
# Prefers /usr/bin/python3 (the interpreter Debian's pybind11 and numpy belong to) unless
# Python3_EXECUTABLE is given.
option(FRLQ_BUILD_PYTHON "Build the Python module (needs pybind11-dev and python3-dev)" ON)
if(NOT FRLQ_BUILD_PYTHON)
  message(STATUS "frlq Python module: disabled (FRLQ_BUILD_PYTHON=OFF)")
  return()
endif()
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
if(Python3_FOUND)
  find_package(pybind11 CONFIG QUIET)
endif()
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(STATUS "frlq Python module: not built (Python3 development files found: "
                 "${Python3_FOUND}, pybind11 found: ${pybind11_FOUND}; apt-get install "
                 "pybind11-dev python3-dev)")
  return()
endif()
message(STATUS "frlq Python module: enabled (pybind11 ${pybind11_VERSION}, Python "
               "${Python3_VERSION} at ${Python3_EXECUTABLE})")

pybind11_add_module(frlq_python MODULE frlq_python.cc)
set_target_properties(frlq_python PROPERTIES OUTPUT_NAME frlq
                                             LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
target_link_libraries(frlq_python PRIVATE frlq::pipeline frlq::tune frlq::identify
                                          frlq::control)
set(FRLQ_PYTHON_INSTALL_DIR lib/python3/dist-packages CACHE STRING
    "Where `cmake --install` puts the Python module (relative to the prefix)")
install(TARGETS frlq_python LIBRARY DESTINATION ${FRLQ_PYTHON_INSTALL_DIR} COMPONENT python)

if(FRLQ_BUILD_TESTS)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import pytest, numpy"
                  RESULT_VARIABLE FRLQ_PYTEST_MISSING OUTPUT_QUIET ERROR_QUIET)
  if(FRLQ_PYTEST_MISSING)
    message(STATUS "frlq Python tests: not registered (pytest or numpy missing for "
                   "${Python3_EXECUTABLE}; apt-get install python3-pytest python3-numpy)")
  else()
    set(FRLQ_PYTHON_TEST_ENV "PYTHONPATH=${CMAKE_BINARY_DIR}/python"
                             "FRLQ_SOURCE_DIR=${PROJECT_SOURCE_DIR}" "MPLBACKEND=Agg")
    add_test(NAME python_module
             COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                     ${CMAKE_CURRENT_SOURCE_DIR}/tests
             WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
    set_tests_properties(python_module PROPERTIES ENVIRONMENT "${FRLQ_PYTHON_TEST_ENV}")
    # Importable after install: the module installed alone (component python) into a fresh
    # prefix and imported from there, outside the build tree.
    set(FRLQ_PYTHON_PREFIX ${CMAKE_BINARY_DIR}/python/install_test_prefix)
    add_test(NAME python_module_installed
             COMMAND sh -c "rm -rf '${FRLQ_PYTHON_PREFIX}' && \
${CMAKE_COMMAND} --install '${CMAKE_BINARY_DIR}' --component python --prefix '${FRLQ_PYTHON_PREFIX}' \
> /dev/null && cd / && PYTHONPATH='${FRLQ_PYTHON_PREFIX}/${FRLQ_PYTHON_INSTALL_DIR}' \
${Python3_EXECUTABLE} -c \"import frlq, numpy; assert frlq.__file__.startswith('${FRLQ_PYTHON_PREFIX}'), frlq.__file__; \
print(frlq.__file__, frlq.solve_care(-numpy.eye(1), numpy.eye(1), numpy.eye(1), numpy.eye(1))['X'])\"")
    # The example is a test too (it must run, plot into a file and check its own numbers).
    add_test(NAME python_example_step_response
             COMMAND ${Python3_EXECUTABLE}
                     ${PROJECT_SOURCE_DIR}/examples/python/step_response.py
                     --output ${CMAKE_BINARY_DIR}/python/step_response.png
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(python_example_step_response PROPERTIES
                         ENVIRONMENT "${FRLQ_PYTHON_TEST_ENV}")
    # `frlq evaluate` on 30 random 13-state IIBM plants against the independent closed-loop
    # simulation of tests/pipeline (the plant's matrices from this module; the two-mass variant,
    # with the plant written from its physics, is registered in tests/pipeline).
    if(TARGET frlq)
      add_test(NAME pipeline_independent_evaluation_check_iibm
               COMMAND ${Python3_EXECUTABLE}
                       ${PROJECT_SOURCE_DIR}/tests/pipeline/independent_evaluation_check.py
                       $<TARGET_FILE:frlq> ${CMAKE_BINARY_DIR}/python/independent_evaluation_check
                       --draws 30 --seed 3 --problem iibm_axis1
                       --python-module-dir ${CMAKE_BINARY_DIR}/python)
      set_tests_properties(pipeline_independent_evaluation_check_iibm PROPERTIES
                           TIMEOUT 600 LABELS end_to_end)
    endif()
  endif()
endif()
