# peduncle_core: everything a robot or a script needs. No Qt, no VTK rendering.

file(READ "${PROJECT_SOURCE_DIR}/resources/labels.json" PEDUNCLE_LABELS_JSON)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             "${PROJECT_SOURCE_DIR}/resources/labels.json")
configure_file(src/cloud/LabelSchemaData.cpp.in "${CMAKE_CURRENT_BINARY_DIR}/LabelSchemaData.cpp" @ONLY)

add_library(peduncle_core
  # base
  src/base/AtomicFile.cpp
  src/base/Error.cpp
  src/base/Random.cpp
  src/base/Progress.cpp
  src/base/FileBytes.h
  src/base/JsonLimits.h
  # cloud
  src/cloud/FirstView.cpp
  src/cloud/LabelHistory.cpp
  src/cloud/LabelMap.cpp
  src/cloud/LabelSchema.cpp
  src/cloud/LabeledCloud.cpp
  # detector
  src/detector/BatchPredictor.cpp
  src/detector/ClassProposer.cpp
  src/detector/Detector.cpp
  src/detector/LibsvmSupport.cpp
  src/detector/LibsvmSupport.h
  src/detector/LibsvmText.cpp
  src/detector/LibsvmText.h
  src/detector/LiveTrainer.cpp
  src/detector/Model.cpp
  src/detector/NamedConfig.cpp
  src/detector/RbfKernel.h
  src/detector/RbfKernelAvx2.cpp
  src/detector/RbfKernelAvx2F32.cpp
  src/detector/RbfKernelAvx512F32.cpp
  src/detector/RbfKernelGeneric.cpp
  src/detector/Sampling.cpp
  src/detector/Training.cpp
  # eval
  src/eval/DatasetStats.cpp
  src/eval/Evaluate.cpp
  src/eval/Experiments.cpp
  src/eval/Holdout.cpp
  src/eval/ReproducePlan.cpp
  src/eval/PaperReference.cpp
  src/eval/PosePlan.cpp
  src/eval/Review.cpp
  src/eval/PlanFiles.h
  src/eval/ScorePlan.cpp
  src/eval/SweepPlan.cpp
  src/eval/Tune.cpp
  # features
  src/features/ColourFeatures.cpp
  src/features/ContextFeatures.cpp
  src/features/FeatureBlocks.h
  src/features/FeatureCache.cpp
  src/features/Features.cpp
  src/features/GeometryFeatures.cpp
  src/features/NeighbourDistances.cpp
  src/features/NeighbourDistances.h
  src/features/PointTree.cpp
  src/features/PointTree.h
  src/features/PreparedCloud.cpp
  src/features/Preprocess.cpp
  src/features/UnitsCheck.cpp
  # io
  src/io/CloudIO.cpp
  src/io/Dataset.cpp
  src/io/FormatCommon.cpp
  src/io/FormatCommon.h
  src/io/LabelPatch.cpp
  src/io/LabelPatch.h
  src/io/LabelSidecar.cpp
  src/io/MappedFile.cpp
  src/io/MappedFile.h
  src/io/PcdFormat.cpp
  src/io/PlyFormat.cpp
  src/io/RgbdFrame.cpp
  src/io/TextFormat.cpp
  src/io/TruthFile.cpp
  # label
  src/label/OneClick.cpp
  src/label/RegionGrow.cpp
  src/label/ScreenSelector.cpp
  # pose
  src/pose/CloudCuts.cpp
  src/pose/CutEvaluation.cpp
  src/pose/CutPose.cpp
  src/pose/PointClusters.cpp
  # synth
  src/synth/Synth.cpp
  src/synth/SynthDataset.cpp
  src/synth/SynthGeometry.cpp
  src/synth/SynthGeometry.h
  src/synth/SynthScene.cpp
  "${CMAKE_CURRENT_BINARY_DIR}/LabelSchemaData.cpp"
)
target_include_directories(peduncle_core PUBLIC "$<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>"
                                                "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>"
                                         PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/src")
target_link_libraries(peduncle_core
  PUBLIC Eigen3::Eigen
  PRIVATE $<BUILD_INTERFACE:peduncle_warnings> nlohmann_json::nlohmann_json peduncle::pcl_common peduncle::pcl_search
          peduncle::pcl_kdtree peduncle::pcl_sample_consensus
          liblzf::liblzf  # binary_compressed PCD
          PNG::PNG      # the RGB-D frames' PNGs
          ZLIB::ZLIB    # checks a PNG's image stream before libpng decodes it
          libsvm::svm
          OpenMP::OpenMP_CXX)
set_target_properties(peduncle_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
# The RBF kernel is built four times and chosen at run time (BatchPredictor checks the CPU):
# float32 AVX-512F, float32 and double AVX2+FMA, and the portable double one.
set_source_files_properties(src/detector/RbfKernelAvx2.cpp src/detector/RbfKernelAvx2F32.cpp
                            PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma;-O3")
# GCC 12's own avx512fintrin.h reads an "undefined" vector before writing it (a known false
# -Wmaybe-uninitialized in the header's casts): not in our code.
set_source_files_properties(src/detector/RbfKernelAvx512F32.cpp
                            PROPERTIES COMPILE_OPTIONS "-mavx512f;-mavx2;-mfma;-O3;-Wno-maybe-uninitialized")
set_source_files_properties(src/detector/RbfKernelGeneric.cpp PROPERTIES COMPILE_OPTIONS "-O3")
# These restate PCL's and FLANN's float arithmetic to give their results to the bit: no fused
# multiply-adds there, whatever flags a build adds (GCC contracts by default when FMA is on).
set_source_files_properties(src/features/NeighbourDistances.cpp src/features/GeometryFeatures.cpp
                            PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
