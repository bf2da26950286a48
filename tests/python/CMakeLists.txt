# The Python package's pytest suite (python/, docs/python.md) against the build tree's package
# (build/python) and CLI, on the test device; skipped, saying why, without pytest or numpy.
if(NOT VKLABEL_BUILD_PYTHON)
  return()
endif()
execute_process(COMMAND ${Python3_EXECUTABLE} -c "import pytest, numpy, yaml"
                RESULT_VARIABLE vklabel_pytest_missing OUTPUT_QUIET ERROR_QUIET)
if(vklabel_pytest_missing)
  add_test(NAME python_package
           COMMAND ${CMAKE_COMMAND} -E echo "skipped: ${Python3_EXECUTABLE} lacks pytest, numpy or yaml (Debian: python3-pytest python3-numpy python3-yaml)")
  set_tests_properties(python_package PROPERTIES SKIP_REGULAR_EXPRESSION "skipped:")
  return()
endif()
add_test(NAME python_package
         COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(python_package PROPERTIES
  TIMEOUT 300
  ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1;PYTHONPATH=${PROJECT_BINARY_DIR}/python;VKLABEL_BINARY=$<TARGET_FILE:vklabel>;VKLABEL_DATA=${PROJECT_SOURCE_DIR}/../shared/data;VKLABEL_TEST_OUTPUT=${PROJECT_BINARY_DIR}/test-output/python")
