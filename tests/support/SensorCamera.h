#pragma once

#include <Eigen/Core>
#include <cmath>

namespace peduncle::test {

/// A pinhole camera at the origin looking along +z with -y up (the sensor view), as an OpenGL
/// view-projection matrix for a width x height viewport with a 45-degree vertical field of view.
inline Eigen::Matrix4f sensorViewProjection(int width, int height) {
  const float f = 1.0f / std::tan(0.5f * 45.0f * 3.14159265f / 180.0f);
  const float aspect = float(width) / float(height), n = 0.01f, fa = 10.0f;
  Eigen::Matrix4f proj = Eigen::Matrix4f::Zero();
  proj(0, 0) = f / aspect;
  proj(1, 1) = f;
  proj(2, 2) = (fa + n) / (n - fa);
  proj(2, 3) = 2 * fa * n / (n - fa);
  proj(3, 2) = -1;
  // Camera looks along +z with -y up: OpenGL eye space looks along -z with +y up.
  Eigen::Matrix4f view = Eigen::Matrix4f::Identity();
  view(1, 1) = -1;
  view(2, 2) = -1;
  return proj * view;
}

}  // namespace peduncle::test
