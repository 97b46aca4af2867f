#pragma once

#include "peduncle/core/detector/Training.h"
#include "peduncle/core/features/Features.h"
#include "peduncle/core/features/Preprocess.h"

namespace peduncle::core {

/// A whole detector configuration: preprocessing, features and training.
struct DetectorConfig {
  PreprocessConfig preprocess;
  FeatureConfig features;
  TrainOptions train;
};

}  // namespace peduncle::core
