# Benchmarks: built with the project, run by hand (they are not CTest tests). Each reports its
# ratios against a reference measured in the same run.
find_package(benchmark REQUIRED)

add_library(peduncle_bench_support INTERFACE)
target_include_directories(peduncle_bench_support INTERFACE "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(peduncle_bench_support INTERFACE benchmark::benchmark peduncle_test_support)

add_executable(peduncle_bench_load LoadBench.cpp)
target_link_libraries(peduncle_bench_load PRIVATE peduncle_core peduncle_bench_support
                                                  peduncle_warnings peduncle::pcl_io)

add_executable(peduncle_bench_predict PredictBench.cpp)
target_link_libraries(peduncle_bench_predict PRIVATE peduncle_core peduncle_bench_support
                                                     peduncle_warnings OpenMP::OpenMP_CXX)
add_executable(peduncle_bench_live LiveBench.cpp)
target_link_libraries(peduncle_bench_live PRIVATE peduncle_core peduncle_bench_support
                                                  peduncle_warnings OpenMP::OpenMP_CXX)
add_executable(peduncle_bench_frame FrameBench.cpp)
target_link_libraries(peduncle_bench_frame PRIVATE peduncle_core peduncle_bench_support
                                                   peduncle_warnings peduncle::pcl_features
                                                   peduncle::pcl_filters peduncle::pcl_search)
add_executable(peduncle_bench_features FeaturesBench.cpp)
target_link_libraries(peduncle_bench_features PRIVATE peduncle_core peduncle_bench_support
                                                      peduncle_warnings)

add_executable(peduncle_bench_toyclouds ToyClouds.cpp)
target_link_libraries(peduncle_bench_toyclouds PRIVATE peduncle_core peduncle_test_support
                                                       peduncle_warnings)

add_executable(peduncle_bench_selection SelectionBench.cpp)
target_link_libraries(peduncle_bench_selection PRIVATE peduncle_core peduncle_bench_support
                                                       peduncle_warnings)

add_executable(peduncle_bench_labelling LabellingBench.cpp)
target_link_libraries(peduncle_bench_labelling PRIVATE peduncle_core peduncle_bench_support
                                                       peduncle_warnings)

# Needs a display (xvfb-run): the labelling view's stroke update, frame time and Open to frame.
add_executable(peduncle_bench_view ViewBench.cpp)
target_link_libraries(peduncle_bench_view PRIVATE peduncle_ui peduncle_bench_support
                                                  peduncle_warnings peduncle::pcl_io)

add_executable(peduncle_bench_cutpose CutPoseBench.cpp)
target_link_libraries(peduncle_bench_cutpose PRIVATE peduncle_core peduncle_bench_support
                                                     peduncle_warnings)
target_compile_definitions(peduncle_bench_cutpose PRIVATE PEDUNCLE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(peduncle_bench_tune TuneBench.cpp)
target_link_libraries(peduncle_bench_tune PRIVATE peduncle_core peduncle_test_support
                                                  peduncle_warnings)

# The scripted annotator (issue 12); needs a display (xvfb-run). Its engine, peduncle_annotator,
# is defined with the ui tests (tests/ui), which run it as ui.Annotate.
add_executable(peduncle_bench_annotate AnnotateBench.cpp)
target_link_libraries(peduncle_bench_annotate PRIVATE peduncle_annotator peduncle_test_support
                                                      peduncle_warnings nlohmann_json::nlohmann_json)

add_executable(peduncle_bench_assist AssistBench.cpp)
target_link_libraries(peduncle_bench_assist PRIVATE peduncle_core peduncle_bench_support
                                                    peduncle_warnings)

# Needs a display (xvfb-run): a 20M-point cloud in the app (issue 14).
find_package(Qt5 5.15 REQUIRED COMPONENTS Test)
add_executable(peduncle_bench_bigcloud BigCloudBench.cpp)
target_link_libraries(peduncle_bench_bigcloud PRIVATE peduncle_ui peduncle_warnings
                                                      peduncle::pcl_io Qt5::Test)
