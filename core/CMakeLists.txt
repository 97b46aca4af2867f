# peduncle_core: everything a robot or a script needs. No Qt, no VTK rendering.

file(READ "${PROJECT_SOURCE_DIR}/resources/labels.json" PEDUNCLE_LABELS_JSON)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             "${PROJECT_SOURCE_DIR}/resources/labels.json")
configure_file(src/LabelSchemaData.cpp.in "${CMAKE_CURRENT_BINARY_DIR}/LabelSchemaData.cpp" @ONLY)

add_library(peduncle_core
  src/AtomicFile.cpp
  src/BatchPredictor.cpp
  src/CloudIO.cpp
  src/Dataset.cpp
  src/DatasetStats.cpp
  src/Detector.cpp
  src/Evaluate.cpp
  src/FileBytes.h
  src/Features.cpp
  src/FormatCommon.cpp
  src/LabeledCloud.cpp
  src/LabelHistory.cpp
  src/LabelMap.cpp
  src/LabelSchema.cpp
  src/LabelSidecar.cpp
  src/LiveTrainer.cpp
  src/MappedFile.cpp
  src/NamedConfig.cpp
  src/Model.cpp
  src/PcdFormat.cpp
  src/PlyFormat.cpp
  src/RegionGrow.cpp
  src/Review.cpp
  src/RbfKernelAvx2.cpp
  src/ScreenSelector.cpp
  src/RbfKernelGeneric.cpp
  src/Synth.cpp
  src/SynthDataset.cpp
  src/Pipeline.cpp
  src/Preprocess.cpp
  src/TextFormat.cpp
  src/Tune.cpp
  "${CMAKE_CURRENT_BINARY_DIR}/LabelSchemaData.cpp"
)
target_include_directories(peduncle_core PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include"
                                         PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/src")
target_link_libraries(peduncle_core
  PUBLIC Eigen3::Eigen
  PRIVATE peduncle_warnings nlohmann_json::nlohmann_json peduncle::pcl_common peduncle::pcl_io peduncle::pcl_features
          peduncle::pcl_filters peduncle::pcl_search peduncle::pcl_kdtree
          peduncle::pcl_sample_consensus
          libsvm::svm
          OpenMP::OpenMP_CXX)
set_target_properties(peduncle_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
# The RBF kernel is built twice and chosen at run time (BatchPredictor checks the CPU).
set_source_files_properties(src/RbfKernelAvx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma;-O3")
set_source_files_properties(src/RbfKernelGeneric.cpp PROPERTIES COMPILE_OPTIONS "-O3")
