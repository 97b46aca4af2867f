# Benchmarks: built with the project, run by hand (they are not CTest tests). Each reports its
# ratios against a reference measured in the same run.
find_package(benchmark REQUIRED)

add_library(peduncle_bench_support INTERFACE)
target_include_directories(peduncle_bench_support INTERFACE "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(peduncle_bench_support INTERFACE benchmark::benchmark peduncle_test_support)

add_executable(peduncle_bench_load LoadBench.cpp)
target_link_libraries(peduncle_bench_load PRIVATE peduncle_core peduncle_bench_support
                                                  peduncle_warnings peduncle::pcl_io)
