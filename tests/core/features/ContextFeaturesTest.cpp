// Guards against context features that use the labels, or a sphere fit that misses the fruit
// or accepts too few points.
#include "peduncle/core/features/ContextFeatures.h"

#include <gtest/gtest.h>

#include <cmath>

#include "peduncle/core/features/Features.h"
#include "peduncle/core/features/Preprocess.h"
#include "peduncle/core/synth/Synth.h"

using namespace peduncle;

namespace {

TEST(ContextFeatures, ContextFindsTheFruitWithoutLabels) {
  int found = 0;
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    core::SynthParams p;
    p.seed = seed;
    core::SynthTruth truth;
    auto cloud = core::generatePepperCloud(p, &truth);
    for (auto& l : cloud.labels())
      l = 0;  // no ground truth reaches the features
    auto cleaned = core::preprocess(cloud, core::PreprocessConfig{}).value().cloud;
    auto cfg = core::FeatureConfig::fromList("hsv,context").value();
    auto f = core::computeFeatures(cleaned, cfg);
    ASSERT_TRUE(f.ok()) << f.error().message();
    EXPECT_TRUE(f.value().values.allFinite());
    if (f.value().fruitFound && (f.value().fruitCentre - truth.fruitCentre).norm() < 0.025f)
      ++found;
  }
  EXPECT_GE(found, 4) << "the sphere fit should find the fruit in most scenes";
}

TEST(ContextFeatures, SphereFitFindsABallAndRefusesTooFewPoints) {
  core::LabeledCloud ball;
  const Eigen::Vector3f centre(0.01f, -0.02f, 0.45f);
  const float r = 0.04f;
  const int n = 3000;
  const float golden = 3.14159265f * (3.0f - std::sqrt(5.0f));
  for (int i = 0; i < n; ++i) {
    const float y = 1.0f - 2.0f * (i + 0.5f) / n;
    const float rad = std::sqrt(1.0f - y * y);
    const float phi = golden * i;
    ball.addPoint(centre + r * Eigen::Vector3f(rad * std::cos(phi), y, rad * std::sin(phi)),
                  {200, 30, 20});
  }
  Eigen::Vector3f found;
  float radius = 0;
  ASSERT_TRUE(core::fitFruitSphere(ball, found, radius));
  EXPECT_LT((found - centre).norm(), 0.002f);
  EXPECT_NEAR(radius, r, 0.002f);

  core::LabeledCloud few;
  for (int i = 0; i < 10; ++i)
    few.addPoint({0.01f * i, 0, 0.4f}, {1, 2, 3});
  EXPECT_FALSE(core::fitFruitSphere(few, found, radius));
  EXPECT_NEAR(radius, 0.04f, 1e-6f);  // the documented fallback: centroid and 4 cm
  EXPECT_NEAR(found.x(), 0.045f, 1e-5f);
}

}  // namespace
