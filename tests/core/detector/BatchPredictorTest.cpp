// The batched predictor against libsvm's svm_predict_values, for each RBF kernel (the fastest the
// CPU has: float32 AVX-512 where it has AVX-512F; float32 AVX2, double AVX2, portable double): on
// >= 10,000 points with a random model of >= 5,000 support vectors, and on toy scenes' features
// with a model trained on another scene (paper config): |df| <= 1e-4 max(1, |f|) everywhere, the
// same sign where |f| > 1e-3, and the same PR AUC (the same ranking) to 1e-6.

#include <gtest/gtest.h>

#include <random>

#include "SyntheticModel.h"
#include "TestSupport.h"
#include "ToyPepper.h"
#include "peduncle/core/cloud/LabelSchema.h"
#include "peduncle/core/detector/BatchPredictor.h"
#include "peduncle/core/detector/Detector.h"
#include "peduncle/core/eval/Evaluate.h"
#include "peduncle/core/features/PreparedCloud.h"

using namespace peduncle;

namespace {

enum class Kernel { Fastest, Avx2F32, Double, Portable };

void choose(core::BatchPredictor& predictor, Kernel kernel) {
  if (kernel == Kernel::Avx2F32)
    predictor.useAvx2Kernel();
  if (kernel == Kernel::Double)
    predictor.useDoubleKernel();
  if (kernel == Kernel::Portable)
    predictor.usePortableKernel();
}

/// Every point against libsvm: the tolerance, the sign and the PR curve of `positive`.
void expectAgreement(const core::Model& model, const core::BatchPredictor& predictor,
                     const core::FeatureMatrix& rows, const std::vector<uint8_t>& positive,
                     double trivialScore) {
  const std::size_t n = static_cast<std::size_t>(rows.rows());
  const auto fast = predictor.decision(rows);
  ASSERT_EQ(fast.size(), n);
  std::vector<float> reference(n);
  std::size_t nontrivial = 0, worst = 0;
  double worstRatio = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double f = model.decisionLibsvm(rows.values.row(static_cast<Eigen::Index>(i)).data());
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
    if (std::abs(f - trivialScore) > 1e-2)
      ++nontrivial;  // kernel terms actually contribute
  }
  EXPECT_GT(nontrivial, n / 2) << "the test model barely touches the points";
  const auto a = core::precisionRecall(fast, positive).value();
  const auto b = core::precisionRecall(reference, positive).value();
  EXPECT_NEAR(a.aucPr, b.aucPr, 1e-6);
  EXPECT_NEAR(a.averagePrecision, b.averagePrecision, 1e-6);
  std::printf(
      "batched path %s; worst |df|/tolerance %.3g at point %zu; AUC %.6f; %zu of %zu "
      "points touched\n",
      predictor.path(), worstRatio, worst, a.aucPr, nontrivial, n);
}

class BatchPredictorAgreement : public ::testing::TestWithParam<Kernel> {};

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
  choose(predictor, GetParam());
  ASSERT_TRUE(predictor.batched());
  expectAgreement(model.value(), predictor, rows, positive, -0.731);
}

/// A paper-config model (unscaled HSV + FPFH-33, RBF gamma 0.01, C 100) trained on one toy
/// scene, and the features and labels of other scenes (the test set the PR curve is over).
struct RealCase {
  core::Model model;
  core::FeatureMatrix rows;
  std::vector<uint8_t> positive;
  std::string failure;
};

void build(RealCase& r) {
  const core::PreprocessConfig pre;
  const core::FeatureConfig feat;
  auto train = core::prepareCloud(test::toyPepper(5), "train", pre, feat);
  if (!train.ok())
    return void(r.failure = train.error().message());
  core::TrainOptions options;
  options.svm.gamma = 0.01;
  options.svm.C = 100;
  options.maxSamples = 3000;
  auto model = core::trainDetector({&train.value()}, {pre, feat, options});
  if (!model.ok())
    return void(r.failure = model.error().message());
  r.model = std::move(model).value();
  for (uint32_t seed = 6; seed < 18; ++seed) {
    auto scene = core::prepareCloud(test::toyPepper(seed, seed % 3 == 0), "test", pre, feat);
    if (!scene.ok())
      return void(r.failure = scene.error().message());
    const auto& f = scene.value().features;
    const Eigen::Index first = r.rows.rows();
    r.rows.values.conservativeResize(first + f.rows(), f.values.cols());
    r.rows.values.bottomRows(f.rows()) = f.values;
    for (uint32_t label : scene.value().cloud.labels())
      r.positive.push_back(label == core::kPeduncle);
  }
}

const RealCase& realCase() {
  static const RealCase c = [] {
    RealCase r;
    build(r);
    return r;
  }();
  return c;
}

TEST_P(BatchPredictorAgreement, AgreesWithLibsvmWithATrainedModelOnItsTestScenes) {
  const RealCase& c = realCase();
  ASSERT_TRUE(c.failure.empty()) << c.failure;
  ASSERT_GE(c.model.supportVectors(), 100u);
  ASSERT_GT(c.rows.rows(), 10000);
  core::BatchPredictor predictor(c.model);
  choose(predictor, GetParam());
  const double rho = c.model.decisionLibsvm(std::vector<float>(36, 1e6f).data());
  expectAgreement(c.model, predictor, c.rows, c.positive, rho);
}

INSTANTIATE_TEST_SUITE_P(Kernels, BatchPredictorAgreement,
                         ::testing::Values(Kernel::Fastest, Kernel::Avx2F32, Kernel::Double,
                                           Kernel::Portable),
                         [](const auto& p) {
                           return p.param == Kernel::Fastest   ? "fastest"
                                  : p.param == Kernel::Avx2F32 ? "avx2f32"
                                  : p.param == Kernel::Double  ? "double"
                                                               : "portable";
                         });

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
