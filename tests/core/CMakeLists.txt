add_executable(peduncle_core_tests
  base/AtomicFileTest.cpp
  base/ErrorTest.cpp
  base/RandomTest.cpp
  cloud/FirstViewTest.cpp
  cloud/LabelHistoryTest.cpp
  cloud/LabelSchemaTest.cpp
  io/CloudIOErrorTest.cpp
  io/CloudIORefusalTest.cpp
  io/CloudIOTest.cpp
  io/ForeignFormatsTest.cpp
  io/LabelSidecarTest.cpp
  io/LabelsInPlaceTest.cpp
  io/PclInteropTest.cpp
  io/RgbdFrameTest.cpp
  io/SensorPoseFlagTest.cpp
  io/TruthFileTest.cpp
  features/ColourFeaturesTest.cpp
  features/ContextFeaturesTest.cpp
  features/FeatureCacheTest.cpp
  features/FeaturesTest.cpp
  features/GeometryFeaturesTest.cpp
  features/NeighbourDistancesTest.cpp
  features/PreparedCloudTest.cpp
  features/PreprocessTest.cpp
  features/UnitsCheckTest.cpp
  detector/BatchPredictorTest.cpp
  detector/ClassProposerTest.cpp
  detector/DetectorTest.cpp
  detector/LiveTrainerTest.cpp
  detector/ModelTest.cpp
  detector/NamedConfigTest.cpp
  detector/TrainingTest.cpp
  eval/EvaluateTest.cpp
  eval/ExperimentsTest.cpp
  eval/HoldoutTest.cpp
  eval/PaperReferenceTest.cpp
  eval/ReproducePlanTest.cpp
  eval/ReviewTest.cpp
  eval/SweepPlanTest.cpp
  eval/TuneTest.cpp
  label/OneClickTest.cpp
  label/RegionGrowTest.cpp
  pose/CutPoseTest.cpp
  pose/PointClustersTest.cpp
  label/ScreenSelectorTest.cpp
  synth/SynthTest.cpp
)
# The private clustering (pose) and neighbour distances (features) are tested against PCL's
# kd-tree directly.
target_include_directories(peduncle_core_tests PRIVATE ${PROJECT_SOURCE_DIR}/core/src/pose
                           ${PROJECT_SOURCE_DIR}/core/src)
target_link_libraries(peduncle_core_tests PRIVATE peduncle_core peduncle_test_support
  peduncle_warnings peduncle::pcl_io peduncle::pcl_features peduncle::pcl_filters VTK::IOImage ZLIB::ZLIB libsvm::svm nlohmann_json::nlohmann_json
  GTest::gtest_main)
gtest_discover_tests(peduncle_core_tests DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS core ${PEDUNCLE_TEST_PROPERTIES})

# The metric cross-check against scikit-learn (Debian's python3-sklearn, installed by
# .ci/install-deps.sh). It runs in every build; without /usr/bin/python3 or scikit-learn it fails.
add_executable(peduncle_metrics_tool eval/MetricsTool.cpp)
target_link_libraries(peduncle_metrics_tool PRIVATE peduncle_core peduncle_warnings)
find_program(PEDUNCLE_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT PEDUNCLE_SYSTEM_PYTHON)
  set(PEDUNCLE_SYSTEM_PYTHON /usr/bin/python3)  # missing: the test fails and says so
endif()
add_test(NAME core.MetricsAgreeWithScikitLearn
         COMMAND ${PEDUNCLE_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/eval/check_metrics_sklearn.py
                 $<TARGET_FILE:peduncle_metrics_tool>)
set_tests_properties(core.MetricsAgreeWithScikitLearn PROPERTIES LABELS core TIMEOUT 300)
