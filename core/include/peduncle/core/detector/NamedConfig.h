#pragma once

#include <string>

#include "peduncle/core/base/Error.h"
#include "peduncle/core/detector/Model.h"
#include "peduncle/core/features/Features.h"
#include "peduncle/core/features/Preprocess.h"

namespace peduncle::core {

/// A whole detector configuration: preprocessing, features and training.
struct DetectorConfig {
  PreprocessConfig preprocess;
  FeatureConfig features;
  TrainOptions train;
};

/// "paper": HSV + FPFH-33 unscaled, RBF gamma 0.01, C 100 (Sa et al. 2017).
/// "best": the configuration that measurably wins on the synthetic paper preset (see README):
/// circular hue + multi-scale FPFH + context features, standardised, RBF gamma 0.002, C 10.
Result<DetectorConfig> namedConfig(const std::string& name);

}  // namespace peduncle::core
