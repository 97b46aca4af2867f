# The regression corpus runs in every build (no clang needed); the libFuzzer targets only with
# -DPEDUNCLE_FUZZ=ON (clang++, libclang-rt-14-dev). README "Reliability" says how to run them.

add_executable(peduncle_fuzz_regression_tests RegressionCorpusTest.cpp)
target_link_libraries(peduncle_fuzz_regression_tests PRIVATE peduncle_core peduncle_test_support
  peduncle_warnings VTK::IOImage GTest::gtest_main)
gtest_discover_tests(peduncle_fuzz_regression_tests TEST_PREFIX fuzz. DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS "core;fuzz" ${PEDUNCLE_TEST_PROPERTIES})

if(PEDUNCLE_FUZZ)
  foreach(reader ply pcd text model manifest sidecar truth rgbd intrinsics patch)
    add_executable(peduncle_fuzz_${reader} FuzzReader.cpp)
    target_compile_definitions(peduncle_fuzz_${reader} PRIVATE PEDUNCLE_FUZZ_READER="${reader}")
    target_link_libraries(peduncle_fuzz_${reader} PRIVATE peduncle_core peduncle_test_support peduncle_warnings
      VTK::IOImage)
    target_link_options(peduncle_fuzz_${reader} PRIVATE -fsanitize=fuzzer)
  endforeach()
  # PNG-aware mutations (CRCs and the image stream kept valid): FuzzReader.cpp.
  target_compile_definitions(peduncle_fuzz_rgbd PRIVATE PEDUNCLE_FUZZ_PNG_MUTATOR=1)
  target_link_libraries(peduncle_fuzz_rgbd PRIVATE ZLIB::ZLIB)
endif()
