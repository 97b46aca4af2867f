#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "peduncle/core/cloud/LabeledCloud.h"

namespace peduncle::core {

/// Per-point normals (radius r_N, PCL's OpenMP estimator) oriented towards the sensor origin.
/// A point with fewer than 3 neighbours within r_N gets the unit vector towards the sensor.
std::vector<Eigen::Vector3f> estimateNormals(const LabeledCloud& cloud, double radius,
                                             std::size_t* fallbacks = nullptr);

}  // namespace peduncle::core
