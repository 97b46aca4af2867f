#pragma once

#include <Eigen/Core>

#include "peduncle/core/cloud/LabeledCloud.h"

namespace peduncle::core {

/// The fruit as a sphere fitted robustly (RANSAC, radius 2.5-6 cm) to the cloud; false when no
/// sphere explains enough points (then centroid and 4 cm are used). The context features
/// measure where each point sits relative to it.
bool fitFruitSphere(const LabeledCloud& cloud, Eigen::Vector3f& centre, float& radius);

}  // namespace peduncle::core
