#pragma once

#include <string>

#include "peduncle/core/base/Error.h"
#include "peduncle/core/detector/DetectorConfig.h"

namespace peduncle::core {

/// "paper": HSV + FPFH-33 unscaled, RBF gamma 0.01, C 100 (Sa et al. 2017).
/// "best": the configuration that measurably wins on the synthetic paper preset (see README):
/// circular hue + multi-scale FPFH + context features, standardised, RBF gamma 0.002, C 10.
Result<DetectorConfig> namedConfig(const std::string& name);

}  // namespace peduncle::core
