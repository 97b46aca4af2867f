// The batched predictor against libsvm's svm_predict_values on >= 10,000 points with a model of
// >= 5,000 support vectors: |df| <= 1e-4 max(1, |f|) everywhere, the same sign where |f| > 1e-3,
// and the same PR AUC to 1e-6.

#include <gtest/gtest.h>

#include <random>

#include "SyntheticModel.h"
#include "TestSupport.h"
#include "peduncle/core/detector/BatchPredictor.h"
#include "peduncle/core/eval/Evaluate.h"

using namespace peduncle;

namespace {

class BatchPredictorAgreement : public ::testing::TestWithParam<bool> {};

TEST_P(BatchPredictorAgreement, AgreesWithLibsvm) {
  test::FeatureClusters clusters(40);
  auto model = core::Model::fromLibsvmText(test::syntheticRbfModel(clusters, 5200, 0.01, 100.0),
                                           core::FeatureConfig{}, core::SvmParams{});
  ASSERT_TRUE(model.ok()) << model.error().message();
  ASSERT_GE(model.value().supportVectors(), 5000u);

  const std::size_t n = 10007;  // not a multiple of any block size
  std::mt19937 rng(3);
  core::FeatureMatrix rows;
  rows.values.resize(static_cast<Eigen::Index>(n), 36);
  std::vector<uint8_t> positive(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t c = rng() % clusters.centres.size();
    const auto x = clusters.sample(c, 2.0, rng);
    for (int k = 0; k < 36; ++k)
      rows.values(static_cast<Eigen::Index>(i), k) = x[k];
    positive[i] = c % 4 == 0;
  }
  core::BatchPredictor predictor(model.value());
  if (GetParam())
    predictor.usePortableKernel();
  ASSERT_TRUE(predictor.batched());
  const auto fast = predictor.decision(rows);
  std::vector<float> reference(n);
  std::size_t nontrivial = 0, worst = 0;
  double worstRatio = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double f =
        model.value().decisionLibsvm(rows.values.row(static_cast<Eigen::Index>(i)).data());
    reference[i] = static_cast<float>(f);
    const double tolerance = 1e-4 * std::max(1.0, std::abs(f));
    const double delta = std::abs(double(fast[i]) - f);
    if (delta / tolerance > worstRatio) {
      worstRatio = delta / tolerance;
      worst = i;
    }
    ASSERT_LE(delta, tolerance) << "point " << i << ": libsvm " << f << " batched " << fast[i];
    if (std::abs(f) > 1e-3) {
      ASSERT_EQ(f > 0, fast[i] > 0) << "point " << i;
    }
    if (std::abs(f + 0.731) > 1e-2)
      ++nontrivial;  // kernel terms actually contribute
  }
  EXPECT_GT(nontrivial, n / 2) << "the test model barely touches the points";
  const auto a = core::precisionRecall(fast, positive).value();
  const auto b = core::precisionRecall(reference, positive).value();
  EXPECT_NEAR(a.aucPr, b.aucPr, 1e-6);
  EXPECT_NEAR(a.averagePrecision, b.averagePrecision, 1e-6);
  std::printf("batched path %s; worst |df|/tolerance %.3g at point %zu\n", predictor.path(),
              worstRatio, worst);
}

INSTANTIATE_TEST_SUITE_P(Kernels, BatchPredictorAgreement, ::testing::Values(false, true),
                         [](const auto& p) { return p.param ? "portable" : "fastest"; });

TEST(BatchPredictor, ThreadCountDoesNotChangeScores) {
  test::FeatureClusters clusters(10);
  auto model = core::Model::fromLibsvmText(test::syntheticRbfModel(clusters, 900, 0.01, 100.0),
                                           core::FeatureConfig{}, core::SvmParams{});
  ASSERT_TRUE(model.ok());
  std::mt19937 rng(4);
  core::FeatureMatrix rows;
  rows.values.resize(3001, 36);
  for (Eigen::Index i = 0; i < rows.rows(); ++i) {
    const auto x = clusters.sample(rng() % 10, 2.0, rng);
    for (int k = 0; k < 36; ++k)
      rows.values(i, k) = x[k];
  }
  core::BatchPredictor one(model.value()), all(model.value());
  one.setThreads(1);
  EXPECT_EQ(one.decision(rows), all.decision(rows));
}

}  // namespace
