# Installs the build into a temporary prefix, then configures, builds and runs a separate
# project against it (tests/install/consumer: find_package(PeduncleStudio 0.2), peduncle::core),
# and checks the pkg-config file, the data and the Python module there. Not under
# PEDUNCLE_SANITIZE: an instrumented static library is not something to install.
if(PEDUNCLE_SANITIZE)
  return()
endif()
add_test(NAME install.consumer
         COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.sh" "${CMAKE_COMMAND}"
                 "${PROJECT_BINARY_DIR}" "${CMAKE_CURRENT_SOURCE_DIR}/consumer"
                 "${CMAKE_CURRENT_BINARY_DIR}/work" "${PEDUNCLE_PYTHON_EXECUTABLE}")
set_tests_properties(install.consumer PROPERTIES LABELS install TIMEOUT 600
                     ENVIRONMENT "OMP_NUM_THREADS=2")
