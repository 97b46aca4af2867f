add_executable(peduncle_core_tests
  base/AtomicFileTest.cpp
  base/ErrorTest.cpp
  base/RandomTest.cpp
  cloud/LabelHistoryTest.cpp
  cloud/LabelSchemaTest.cpp
  io/CloudIOErrorTest.cpp
  io/CloudIOTest.cpp
  io/ForeignFormatsTest.cpp
  io/LabelSidecarTest.cpp
  io/PclInteropTest.cpp
  io/TruthFileTest.cpp
  features/ColourFeaturesTest.cpp
  features/ContextFeaturesTest.cpp
  features/FeatureCacheTest.cpp
  features/FeaturesTest.cpp
  features/GeometryFeaturesTest.cpp
  features/PreparedCloudTest.cpp
  features/PreprocessTest.cpp
  detector/BatchPredictorTest.cpp
  detector/DetectorTest.cpp
  detector/LiveTrainerTest.cpp
  detector/ModelTest.cpp
  detector/NamedConfigTest.cpp
  eval/EvaluateTest.cpp
  eval/ExperimentsTest.cpp
  eval/PaperReferenceTest.cpp
  eval/ReviewTest.cpp
  eval/TuneTest.cpp
  label/RegionGrowTest.cpp
  pose/CutPoseTest.cpp
  label/ScreenSelectorTest.cpp
  synth/SynthTest.cpp
)
target_link_libraries(peduncle_core_tests PRIVATE peduncle_core peduncle_test_support
  peduncle_warnings peduncle::pcl_io GTest::gtest_main)
gtest_discover_tests(peduncle_core_tests DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS core ${PEDUNCLE_TEST_PROPERTIES})
