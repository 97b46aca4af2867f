# peduncle_plot: PNG charts drawn headless (offscreen Qt platform, no display needed).
add_executable(peduncle_plot_tests PrChartTest.cpp HeatmapTest.cpp)
target_link_libraries(peduncle_plot_tests PRIVATE peduncle_plot peduncle_test_support
                                                  peduncle_warnings GTest::gtest_main)
gtest_discover_tests(peduncle_plot_tests DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS plot
                                ${PEDUNCLE_TEST_PROPERTIES})
