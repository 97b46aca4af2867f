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

}  // namespace
