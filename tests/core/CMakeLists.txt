add_executable(peduncle_core_tests
  AtomicFileTest.cpp
  CloudIOTest.cpp
  CloudIOErrorTest.cpp
  ForeignFormatsTest.cpp
  LabelHistoryTest.cpp
  LabelSchemaTest.cpp
  LabelSidecarTest.cpp
  LiveTrainerTest.cpp
  BatchPredictorTest.cpp
  DetectorTest.cpp
  EvaluateTest.cpp
  FeaturesTest.cpp
  ModelTest.cpp
  PclInteropTest.cpp
  PreprocessTest.cpp
  RegionGrowTest.cpp
  ReviewTest.cpp
  ScreenSelectorTest.cpp
  SynthTest.cpp
  TuneTest.cpp
)
target_link_libraries(peduncle_core_tests PRIVATE peduncle_core peduncle_test_support
  peduncle_warnings peduncle::pcl_io GTest::gtest_main)
gtest_discover_tests(peduncle_core_tests DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS core ${PEDUNCLE_TEST_PROPERTIES})
