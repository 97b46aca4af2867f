# peduncle_core: everything a robot or a script needs. No Qt, no VTK rendering.

file(READ "${PROJECT_SOURCE_DIR}/resources/labels.json" PEDUNCLE_LABELS_JSON)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             "${PROJECT_SOURCE_DIR}/resources/labels.json")
configure_file(src/LabelSchemaData.cpp.in "${CMAKE_CURRENT_BINARY_DIR}/LabelSchemaData.cpp" @ONLY)

add_library(peduncle_core
  src/AtomicFile.cpp
  src/CloudIO.cpp
  src/FormatCommon.cpp
  src/LabeledCloud.cpp
  src/LabelMap.cpp
  src/LabelSchema.cpp
  src/MappedFile.cpp
  src/PcdFormat.cpp
  src/PlyFormat.cpp
  src/TextFormat.cpp
  "${CMAKE_CURRENT_BINARY_DIR}/LabelSchemaData.cpp"
)
target_include_directories(peduncle_core PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include"
                                         PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/src")
target_link_libraries(peduncle_core
  PUBLIC Eigen3::Eigen
  PRIVATE peduncle_warnings nlohmann_json::nlohmann_json peduncle::pcl_common peduncle::pcl_io
          libsvm::svm
          OpenMP::OpenMP_CXX)
set_target_properties(peduncle_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
