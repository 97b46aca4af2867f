add_executable(peduncle_core_tests
  base/AtomicFileTest.cpp
  io/CloudIOTest.cpp
  io/CloudIOErrorTest.cpp
  io/ForeignFormatsTest.cpp
  cloud/LabelHistoryTest.cpp
  cloud/LabelSchemaTest.cpp
  io/LabelSidecarTest.cpp
  detector/LiveTrainerTest.cpp
  detector/BatchPredictorTest.cpp
  detector/DetectorTest.cpp
  eval/EvaluateTest.cpp
  features/ColourFeaturesTest.cpp
  features/ContextFeaturesTest.cpp
  features/FeaturesTest.cpp
  features/GeometryFeaturesTest.cpp
  detector/ModelTest.cpp
  io/PclInteropTest.cpp
  features/PreprocessTest.cpp
  label/RegionGrowTest.cpp
  eval/ReviewTest.cpp
  label/ScreenSelectorTest.cpp
  synth/SynthTest.cpp
  eval/TuneTest.cpp
)
target_link_libraries(peduncle_core_tests PRIVATE peduncle_core peduncle_test_support
  peduncle_warnings peduncle::pcl_io GTest::gtest_main)
gtest_discover_tests(peduncle_core_tests DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS core ${PEDUNCLE_TEST_PROPERTIES})
