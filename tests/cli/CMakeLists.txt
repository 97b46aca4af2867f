add_executable(peduncle_cli_tests CliTest.cpp CutposeCliTest.cpp DatasetCliTest.cpp KillTest.cpp PipelineCliTest.cpp
                                  PlanCliTest.cpp SchemaCliTest.cpp
                                  ReproduceCliTest.cpp RealCapturesCliTest.cpp)
target_link_libraries(peduncle_cli_tests PRIVATE peduncle_core peduncle_test_support peduncle_warnings
                                                 nlohmann_json::nlohmann_json VTK::IOImage
                                                 GTest::gtest_main)
target_compile_definitions(peduncle_cli_tests PRIVATE PEDUNCLE_CLI="$<TARGET_FILE:peduncle>")
add_dependencies(peduncle_cli_tests peduncle)
gtest_discover_tests(peduncle_cli_tests DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS cli ${PEDUNCLE_TEST_PROPERTIES})
