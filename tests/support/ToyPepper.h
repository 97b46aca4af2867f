#pragma once

// A small labelled toy scene for pipeline tests: a red (or green) sphere as the fruit, a green
// cylinder on top as the peduncle, and a flat dark-green leaf, with colour and depth noise, in
// camera coordinates (sensor at the origin, the scene 0.4 m ahead). Not the dataset generator:
// just enough structure for the classifier to have something to learn.

#include <cmath>
#include <random>

#include "peduncle/core/cloud/LabelSchema.h"
#include "peduncle/core/cloud/LabeledCloud.h"

namespace peduncle::test {

inline core::LabeledCloud toyPepper(uint32_t seed, bool greenFruit = false) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0.0f, 0.0007f);
  std::normal_distribution<float> tint(0.0f, 12.0f);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  core::LabeledCloud c;
  auto colour = [&](float r, float g, float b) {
    auto ch = [&](float v) {
      return static_cast<uint8_t>(std::clamp(v + tint(rng), 0.0f, 255.0f));
    };
    return core::Rgb{ch(r), ch(g), ch(b)};
  };
  const float R = 0.035f + 0.01f * u(rng);
  const Eigen::Vector3f centre(0.01f * (u(rng) - 0.5f), 0.0f, 0.42f);
  // Fruit: the half of the sphere facing the camera, ~2.5 mm spacing.
  for (int i = 0; i < 1400; ++i) {
    const float z = -u(rng);  // towards the camera
    const float a = 6.2831853f * u(rng);
    const float r = std::sqrt(1 - z * z);
    const Eigen::Vector3f p = centre + R * Eigen::Vector3f(r * std::cos(a), r * std::sin(a), z);
    const auto rgb = greenFruit ? colour(60, 130, 40) : colour(190, 25, 30);
    c.addPoint(p + Eigen::Vector3f(noise(rng), noise(rng), noise(rng)), rgb, core::kPepper);
  }
  // Peduncle: a cylinder of radius 5 mm standing on top of the fruit (gravity is +y).
  const Eigen::Vector3f base = centre - Eigen::Vector3f(0, R * 0.95f, 0);
  for (int i = 0; i < 350; ++i) {
    const float h = 0.03f * u(rng);
    const float a = 3.14159265f + 3.14159265f * u(rng);  // the half facing the camera
    const Eigen::Vector3f p =
        base + Eigen::Vector3f(0.005f * std::cos(a), -h, 0.005f * std::sin(a));
    c.addPoint(p + Eigen::Vector3f(noise(rng), noise(rng), noise(rng)), colour(80, 140, 60),
               core::kPeduncle);
  }
  // Leaf: a tilted plane beside the fruit.
  for (int i = 0; i < 500; ++i) {
    const float s = 0.05f * u(rng), t = 0.03f * u(rng);
    const Eigen::Vector3f p =
        centre + Eigen::Vector3f(R + 0.01f + s, -0.02f + t, -0.01f + 0.3f * s);
    c.addPoint(p + Eigen::Vector3f(noise(rng), noise(rng), noise(rng)), colour(40, 100, 35),
               core::kOtherPlant);
  }
  return c;
}

}  // namespace peduncle::test
