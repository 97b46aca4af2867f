find_package(GTest REQUIRED)
include(GoogleTest)

set(PEDUNCLE_TEST_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/data")

add_library(peduncle_test_support INTERFACE)
target_include_directories(peduncle_test_support INTERFACE "${CMAKE_CURRENT_SOURCE_DIR}/support")
target_compile_definitions(peduncle_test_support INTERFACE
  PEDUNCLE_TEST_DATA_DIR="${PEDUNCLE_TEST_DATA_DIR}"
  PEDUNCLE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_subdirectory(core)
add_subdirectory(fuzz)
add_subdirectory(plot)
add_subdirectory(cli)
add_subdirectory(slurm)
add_subdirectory(ui)
add_subdirectory(python)
add_subdirectory(install)
if(PEDUNCLE_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
