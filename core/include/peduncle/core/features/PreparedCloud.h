#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "peduncle/core/base/Error.h"
#include "peduncle/core/base/Progress.h"
#include "peduncle/core/cloud/LabeledCloud.h"
#include "peduncle/core/features/Features.h"
#include "peduncle/core/features/Preprocess.h"
#include "peduncle/core/io/CloudIO.h"

namespace peduncle::core {

/// A cloud read, preprocessed and turned into features: what train, predict and evaluate
/// (CLI and GUI alike) work on.
struct PreparedCloud {
  std::string path;
  std::string name;  ///< file name without folder, for reports
  CloudFileInfo info;
  LabeledCloud cloud;  ///< after preprocessing
  std::vector<int32_t> sourceToOut;
  std::size_t sourcePoints = 0;
  FeatureMatrix features;
};

/// Reads `path`, preprocesses and computes features. Errors name the file.
Result<PreparedCloud> prepareCloud(const std::string& path, const PreprocessConfig& preprocess,
                                   const FeatureConfig& features, Progress* progress = nullptr,
                                   const ReadOptions& read = {});
/// The same from a cloud already in memory (the GUI's open cloud).
Result<PreparedCloud> prepareCloud(const LabeledCloud& cloud, const std::string& name,
                                   const PreprocessConfig& preprocess,
                                   const FeatureConfig& features, Progress* progress = nullptr);

}  // namespace peduncle::core
