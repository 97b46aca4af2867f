// Guards against fits that share one kernel matrix (the sweep's cells along C) drifting from
// libsvm's own fits: every model must be trainModel's, support vector for support vector.
#include <gtest/gtest.h>

#include <cmath>
#include <mutex>

#include "peduncle/core/base/Random.h"
#include "peduncle/core/detector/Training.h"

using namespace peduncle;

namespace {

/// Rows shaped like the paper's features (H in degrees, S and V in 0..1, 33 histogram bins with
/// many zeros), the positive class a noisy region of them.
core::TrainingSet featureLikeRows(std::size_t rows, uint32_t seed) {
  core::TrainingSet set;
  set.dimension = 36;
  core::Random rng(seed);
  auto uniform = [&] { return rng.uniform(); };
  for (std::size_t r = 0; r < rows; ++r) {
    std::vector<float> v(36, 0.0f);
    v[0] = static_cast<float>(360 * uniform());
    v[1] = static_cast<float>(uniform());
    v[2] = static_cast<float>(uniform());
    for (int k = 3; k < 36; ++k)
      if (uniform() < 0.6)
        v[static_cast<std::size_t>(k)] = static_cast<float>(30 * uniform());
    const bool positive = (v[0] > 60 && v[0] < 160 && v[4] > 5) != (uniform() < 0.1);
    set.values.insert(set.values.end(), v.begin(), v.end());
    set.y.push_back(positive ? 1 : -1);
  }
  return set;
}

struct Case {
  core::Kernel kernel;
  double gamma;
  bool standardise, balance;
};

}  // namespace

TEST(TrainingAlongC, EveryModelIsTheOneTrainModelFits) {
  const core::TrainingSet set = featureLikeRows(500, 5);
  core::FeatureConfig features;
  ASSERT_EQ(features.dimension(), 36);
  // Unscaled rbf as the paper fits it; the others standardised, where libsvm converges quickly.
  const std::vector<Case> cases = {{core::Kernel::Rbf, 0.01, false, false},
                                   {core::Kernel::Rbf, 0.5, true, true},
                                   {core::Kernel::Poly, 0.05, true, false},
                                   {core::Kernel::Linear, 1.0, true, false},
                                   {core::Kernel::Sigmoid, 0.01, true, false}};
  for (const Case& c : cases) {
    std::vector<core::TrainOptions> fits;
    for (double C : {0.1, 1.0, 4.0}) {
      core::TrainOptions t;
      t.svm.kernel = c.kernel;
      t.svm.gamma = c.gamma;
      t.svm.C = C;
      t.svm.balance = c.balance;
      t.standardise = c.standardise;
      t.maxSamples = 400;
      fits.push_back(t);
    }
    for (const int threads : {1, 2}) {
      core::SharedKernelOptions shared;
      shared.threads = threads;
      shared.memory = core::kernelMatrixBytes(400) * 2;
      std::vector<std::string> texts(fits.size());
      std::vector<std::size_t> trainPoints(fits.size());
      std::mutex m;
      core::trainModelsAlongC(set, features, {}, fits, shared,
                              [&](std::size_t k, core::Result<core::Model> model) {
                                ASSERT_TRUE(model.ok()) << model.error().message();
                                std::lock_guard<std::mutex> lock(m);
                                texts[k] = model.value().libsvmText();
                                trainPoints[k] = model.value().training.points;
                              });
      for (std::size_t k = 0; k < fits.size(); ++k) {
        auto alone = core::trainModel(set, features, {}, fits[k]);
        ASSERT_TRUE(alone.ok()) << alone.error().message();
        ASSERT_FALSE(texts[k].empty());
        EXPECT_EQ(texts[k], alone.value().libsvmText())
            << core::kernelName(c.kernel) << " gamma " << c.gamma << " C " << fits[k].svm.C
            << " threads " << threads;
        EXPECT_EQ(trainPoints[k], alone.value().training.points);
        EXPECT_GT(alone.value().supportVectors(), 0u);
      }
    }
  }
}

TEST(TrainingAlongC, WithoutRoomForTheMatrixEachFitsAlone) {
  const core::TrainingSet set = featureLikeRows(400, 9);
  std::vector<core::TrainOptions> fits(2);
  fits[1].svm.C = 1;
  core::SharedKernelOptions shared;
  shared.memory = core::kernelMatrixBytes(400) / 2;
  std::vector<std::string> texts(2);
  core::trainModelsAlongC(set, {}, {}, fits, shared,
                          [&](std::size_t k, core::Result<core::Model> model) {
                            ASSERT_TRUE(model.ok());
                            texts[k] = model.value().libsvmText();
                          });
  for (std::size_t k = 0; k < 2; ++k)
    EXPECT_EQ(texts[k], core::trainModel(set, {}, {}, fits[k]).value().libsvmText());
}

TEST(TrainingAlongC, OneClassOnlyIsAnErrorForEveryFit) {
  core::TrainingSet set = featureLikeRows(100, 3);
  std::fill(set.y.begin(), set.y.end(), int8_t(-1));
  std::vector<core::TrainOptions> fits(3);
  core::SharedKernelOptions shared;
  shared.memory = std::size_t(1) << 30;
  int errors = 0;
  core::trainModelsAlongC(set, {}, {}, fits, shared, [&](std::size_t, core::Result<core::Model> m) {
    ++errors;
    ASSERT_FALSE(m.ok());
    EXPECT_EQ(m.error().kind, core::ErrorKind::Invalid);
  });
  EXPECT_EQ(errors, 3);
}
