# The peduncle Python module's tests (pytest under the interpreter the module is built for), one
# CTest per file. They compare the module with the `peduncle` binary built beside it.
if(NOT TARGET _peduncle)
  return()
endif()
execute_process(COMMAND "${PEDUNCLE_PYTHON_EXECUTABLE}" -c "import pytest, numpy"
                RESULT_VARIABLE _pytest_missing OUTPUT_QUIET ERROR_QUIET)
if(_pytest_missing)
  message(STATUS "Python tests: off (${PEDUNCLE_PYTHON_EXECUTABLE} has no pytest or numpy; "
                 "Debian: python3-pytest python3-numpy)")
  return()
endif()
foreach(name cloud errors pipeline interop roundtrip)
  add_test(NAME python.${name}
           COMMAND "${PEDUNCLE_PYTHON_EXECUTABLE}" -m pytest -q -p no:cacheprovider
                   "${CMAKE_CURRENT_SOURCE_DIR}/test_${name}.py"
           WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
  set_tests_properties(python.${name} PROPERTIES LABELS python TIMEOUT 300
    ENVIRONMENT "PYTHONPATH=${PEDUNCLE_PYTHON_BUILD_DIR};PEDUNCLE_SOURCE_DIR=${PROJECT_SOURCE_DIR};PEDUNCLE_CLI=$<TARGET_FILE:peduncle>;OMP_NUM_THREADS=2")
endforeach()

# The examples/ script runs start to end on the sample dataset.
add_test(NAME python.example
         COMMAND "${PEDUNCLE_PYTHON_EXECUTABLE}" "${PROJECT_SOURCE_DIR}/examples/sample_notebook.py"
                 --dataset "${PROJECT_SOURCE_DIR}/datasets/sample/manifest.json"
                 --out "${CMAKE_CURRENT_BINARY_DIR}/example" --max-samples 2000)
set_tests_properties(python.example PROPERTIES LABELS python TIMEOUT 300
  ENVIRONMENT "PYTHONPATH=${PEDUNCLE_PYTHON_BUILD_DIR};MPLBACKEND=Agg;OMP_NUM_THREADS=2")
