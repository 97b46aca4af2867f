find_package(Qt5 5.15 REQUIRED COMPONENTS Test Charts Concurrent)
set(CMAKE_AUTOMOC ON)

# One QtTest executable per source, run by CTest under a display (the README's test command
# wraps ctest in xvfb-run) with the software renderer, label `ui`.
function(peduncle_ui_test name target source timeout)
  add_executable(${target} ${source})
  target_link_libraries(${target} PRIVATE peduncle_ui peduncle_test_support peduncle_warnings
                                          Qt5::Test Qt5::Charts GTest::gtest)
  target_compile_definitions(${target} PRIVATE
    PEDUNCLE_UI_BASELINES="${CMAKE_CURRENT_SOURCE_DIR}/baselines"
    PEDUNCLE_SAMPLE_DIR="${PROJECT_SOURCE_DIR}/datasets/sample")
  add_test(NAME ${name} COMMAND ${target})
  set(environment "QT_QPA_PLATFORM=xcb;LIBGL_ALWAYS_SOFTWARE=1")
  if(PEDUNCLE_SANITIZE)
    # LP_NUM_THREADS=0: LeakSanitizer's exit check crashes in its tracer (SIGSEGV) while
    # llvmpipe's render threads are alive; without them it runs and reports.
    list(APPEND environment "LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tests/lsan.supp"
         "LP_NUM_THREADS=0")
  endif()
  set_tests_properties(${name} PROPERTIES LABELS ui TIMEOUT ${timeout}
                       ENVIRONMENT "${environment}")
endfunction()

peduncle_ui_test(ui.MainWindow peduncle_ui_tests MainWindowTest.cpp 300)
peduncle_ui_test(ui.Labelling peduncle_ui_labelling_tests LabellingTest.cpp 600)
# The CloudCompare round trip reads the saved file back with PCL.
target_link_libraries(peduncle_ui_labelling_tests PRIVATE peduncle::pcl_io)
peduncle_ui_test(ui.PrChart peduncle_ui_chart_tests PrChartViewTest.cpp 300)
peduncle_ui_test(ui.TrainReview peduncle_ui_train_review_tests TrainReviewTest.cpp 900)
peduncle_ui_test(ui.Tuning peduncle_ui_tuning_tests TuningPanelTest.cpp 600)
peduncle_ui_test(ui.CutPose peduncle_ui_cutpose_tests CutPoseTest.cpp 300)
peduncle_ui_test(ui.Assist peduncle_ui_assist_tests AssistTest.cpp 600)
peduncle_ui_test(ui.HostileFiles peduncle_ui_hostile_tests HostileFilesTest.cpp 300)
peduncle_ui_test(ui.KillApp peduncle_ui_kill_tests KillAppTest.cpp 600)

# The job runner is internal to peduncle_ui (ui/src); its test reaches the private header.
add_executable(peduncle_ui_job_runner_tests JobRunnerTest.cpp)
target_link_libraries(peduncle_ui_job_runner_tests PRIVATE peduncle_ui peduncle_warnings Qt5::Test
                                                          Qt5::Concurrent)
target_include_directories(peduncle_ui_job_runner_tests PRIVATE "${PROJECT_SOURCE_DIR}/ui/src")
add_test(NAME ui.JobRunner COMMAND peduncle_ui_job_runner_tests)
set_tests_properties(ui.JobRunner PROPERTIES LABELS ui TIMEOUT 120)

# The soak run: a random session for 60 s (120 s under the sanitizers); built a second time as
# the 30-minute benchmark (run by hand under xvfb-run, or with PEDUNCLE_SOAK_SECONDS).
peduncle_ui_test(ui.Soak peduncle_ui_soak_tests SoakTest.cpp 900)
if(PEDUNCLE_SANITIZE)
  target_compile_definitions(peduncle_ui_soak_tests PRIVATE PEDUNCLE_SOAK_DEFAULT_SECONDS=120)
endif()
if(PEDUNCLE_BUILD_BENCHMARKS)
  add_executable(peduncle_bench_soak SoakTest.cpp)
  target_link_libraries(peduncle_bench_soak PRIVATE peduncle_ui peduncle_test_support
                                                    peduncle_warnings Qt5::Test)
  target_compile_definitions(peduncle_bench_soak PRIVATE PEDUNCLE_SOAK_DEFAULT_SECONDS=1800
    PEDUNCLE_SAMPLE_DIR="${PROJECT_SOURCE_DIR}/datasets/sample")
endif()

# The scripted annotator's engine (tests/bench/Annotator.cpp): used by peduncle_bench_annotate
# and by ui.Annotate (one cloud per policy: targets reached within the cap, counts repeat).
add_library(peduncle_annotator STATIC "${PROJECT_SOURCE_DIR}/tests/bench/Annotator.cpp")
target_include_directories(peduncle_annotator PUBLIC "${PROJECT_SOURCE_DIR}/tests/bench"
                                              PRIVATE "${PROJECT_SOURCE_DIR}/tests/ui")
target_link_libraries(peduncle_annotator PUBLIC peduncle_ui peduncle_core Qt5::Test
                                         PRIVATE peduncle_warnings)
add_executable(peduncle_ui_annotate_tests AnnotateTest.cpp)
target_link_libraries(peduncle_ui_annotate_tests PRIVATE peduncle_annotator peduncle_test_support
                                                         peduncle_warnings Qt5::Test)
# The assist run (about a minute) always; the brush and tools runs take 3-10 minutes each,
# alone on the display: -DPEDUNCLE_ANNOTATE_TESTS=ON registers them too.
option(PEDUNCLE_ANNOTATE_TESTS "ui.Annotate: the scripted annotator's brush and tools policies too (slow)" OFF)
set(annotate_policies assist)
if(PEDUNCLE_ANNOTATE_TESTS)
  list(APPEND annotate_policies brush tools)
endif()
foreach(policy ${annotate_policies})
  add_test(NAME ui.Annotate.${policy} COMMAND peduncle_ui_annotate_tests --policy ${policy})
  # Alone: another window on the same display takes the keyboard focus and the policy's keys
  # (tool, class) would go nowhere.
  set_tests_properties(ui.Annotate.${policy} PROPERTIES LABELS ui TIMEOUT 1800 RUN_SERIAL TRUE
                       ENVIRONMENT "QT_QPA_PLATFORM=xcb;LIBGL_ALWAYS_SOFTWARE=1")
endforeach()
