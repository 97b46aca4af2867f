find_package(Qt5 5.15 REQUIRED COMPONENTS Test)
set(CMAKE_AUTOMOC ON)

# GUI tests run under a display: the README's test command wraps ctest in xvfb-run.
add_executable(peduncle_ui_tests MainWindowTest.cpp)
target_link_libraries(peduncle_ui_tests PRIVATE peduncle_ui peduncle_test_support peduncle_warnings
                                                Qt5::Test GTest::gtest)
vtk_module_autoinit(TARGETS peduncle_ui_tests MODULES VTK::RenderingOpenGL2 VTK::InteractionStyle)
add_test(NAME ui.MainWindow COMMAND peduncle_ui_tests)
set_tests_properties(ui.MainWindow PROPERTIES LABELS ui TIMEOUT 300
                     ENVIRONMENT "QT_QPA_PLATFORM=xcb;LIBGL_ALWAYS_SOFTWARE=1")

add_executable(peduncle_ui_labelling_tests LabellingTest.cpp)
target_link_libraries(peduncle_ui_labelling_tests PRIVATE peduncle_ui peduncle_test_support
                                                          peduncle_warnings Qt5::Test GTest::gtest)
target_compile_definitions(peduncle_ui_labelling_tests
                           PRIVATE PEDUNCLE_UI_BASELINES="${CMAKE_CURRENT_SOURCE_DIR}/baselines")
vtk_module_autoinit(TARGETS peduncle_ui_labelling_tests MODULES VTK::RenderingOpenGL2
                                                                VTK::InteractionStyle)
add_test(NAME ui.Labelling COMMAND peduncle_ui_labelling_tests)
set_tests_properties(ui.Labelling PROPERTIES LABELS ui TIMEOUT 600
                     ENVIRONMENT "QT_QPA_PLATFORM=xcb;LIBGL_ALWAYS_SOFTWARE=1")

find_package(Qt5 5.15 REQUIRED COMPONENTS Charts)
add_executable(peduncle_ui_chart_tests PrChartViewTest.cpp)
target_link_libraries(peduncle_ui_chart_tests PRIVATE peduncle_ui peduncle_warnings Qt5::Test
                                                      Qt5::Charts)
add_test(NAME ui.PrChart COMMAND peduncle_ui_chart_tests)
set_tests_properties(ui.PrChart PROPERTIES LABELS ui TIMEOUT 300
                     ENVIRONMENT "QT_QPA_PLATFORM=xcb;LIBGL_ALWAYS_SOFTWARE=1")

add_executable(peduncle_ui_train_review_tests TrainReviewTest.cpp)
target_link_libraries(peduncle_ui_train_review_tests PRIVATE peduncle_ui peduncle_test_support
                                                             peduncle_warnings Qt5::Test GTest::gtest)
target_compile_definitions(peduncle_ui_train_review_tests
                           PRIVATE PEDUNCLE_SAMPLE_DIR="${PROJECT_SOURCE_DIR}/datasets/sample")
vtk_module_autoinit(TARGETS peduncle_ui_train_review_tests MODULES VTK::RenderingOpenGL2
                                                                   VTK::InteractionStyle)
add_test(NAME ui.TrainReview COMMAND peduncle_ui_train_review_tests)
set_tests_properties(ui.TrainReview PROPERTIES LABELS ui TIMEOUT 900
                     ENVIRONMENT "QT_QPA_PLATFORM=xcb;LIBGL_ALWAYS_SOFTWARE=1")

add_executable(peduncle_ui_tuning_tests TuningPanelTest.cpp)
target_link_libraries(peduncle_ui_tuning_tests PRIVATE peduncle_ui peduncle_test_support
                                                       peduncle_warnings Qt5::Test GTest::gtest)
vtk_module_autoinit(TARGETS peduncle_ui_tuning_tests MODULES VTK::RenderingOpenGL2
                                                             VTK::InteractionStyle)
add_test(NAME ui.Tuning COMMAND peduncle_ui_tuning_tests)
set_tests_properties(ui.Tuning PROPERTIES LABELS ui TIMEOUT 600
                     ENVIRONMENT "QT_QPA_PLATFORM=xcb;LIBGL_ALWAYS_SOFTWARE=1")
