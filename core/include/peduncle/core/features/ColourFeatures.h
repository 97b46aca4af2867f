#pragma once

#include <Eigen/Core>

#include "peduncle/core/cloud/LabeledCloud.h"

namespace peduncle::core {

/// HSV in PCL's convention: H in degrees [0, 360), S and V in [0, 1].
Eigen::Vector3f rgbToHsv(const Rgb& rgb);

}  // namespace peduncle::core
