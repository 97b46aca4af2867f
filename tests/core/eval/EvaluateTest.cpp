// Guards against a wrong PR curve, AUC or AP (a hand-computed case with ties; scikit-learn's
// check is core.MetricsAgreeWithScikitLearn) and a wrong confusion count at a threshold.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "peduncle/core/eval/Evaluate.h"

using namespace peduncle;

namespace {

TEST(PrCurve, HandComputedWithTies) {
  // scores: 0.9(+) 0.8(-) 0.8(+) 0.4(-) 0.4(-) 0.1(+)
  const std::vector<float> s = {0.9f, 0.8f, 0.8f, 0.4f, 0.4f, 0.1f};
  const std::vector<uint8_t> y = {1, 0, 1, 0, 0, 1};
  auto c = core::precisionRecall(s, y).value();
  ASSERT_EQ(c.thresholds.size(), 4u);  // distinct scores
  EXPECT_EQ(c.positives, 3u);
  // thresholds 0.9: tp1 fp0 -> p 1, r 1/3; 0.8: tp2 fp1 -> 2/3, 2/3; 0.4: 2/5, 2/3; 0.1: 1/2, 1
  const double p[] = {1.0, 2.0 / 3, 0.4, 0.5}, r[] = {1.0 / 3, 2.0 / 3, 2.0 / 3, 1.0};
  for (int j = 0; j < 4; ++j) {
    EXPECT_NEAR(c.precision[j], p[j], 1e-12);
    EXPECT_NEAR(c.recall[j], r[j], 1e-12);
  }
  // AP = sum (r_j - r_{j-1}) p_j = 1/3*1 + 1/3*2/3 + 0 + 1/3*1/2
  EXPECT_NEAR(c.averagePrecision, 1.0 / 3 + 2.0 / 9 + 1.0 / 6, 1e-12);
  // Trapezoid from (0,1): 1/3*(1+1)/2 + 1/3*(1+2/3)/2 + 0 + 1/3*(0.4+0.5)/2
  EXPECT_NEAR(c.aucPr, 1.0 / 3 + 5.0 / 18 + 0.15, 1e-12);
  // Best F1: at 0.8 (p=r=2/3) -> 2/3; at 0.1: 2*0.5/1.5 = 2/3 too; the first wins.
  EXPECT_NEAR(c.bestF1, 2.0 / 3, 1e-12);
  EXPECT_FLOAT_EQ(static_cast<float>(c.thresholdAtBestF1), 0.8f);
}

TEST(PrCurve, PerfectAndAllTied) {
  auto perfect = core::precisionRecall({3, 2, 1, 0}, {1, 1, 0, 0}).value();
  EXPECT_DOUBLE_EQ(perfect.averagePrecision, 1.0);
  EXPECT_DOUBLE_EQ(perfect.aucPr, 1.0);
  auto tied = core::precisionRecall({1, 1, 1, 1}, {1, 0, 0, 0}).value();
  EXPECT_EQ(tied.thresholds.size(), 1u);
  EXPECT_DOUBLE_EQ(tied.averagePrecision, 0.25);
  EXPECT_DOUBLE_EQ(tied.aucPr, (1.0 + 0.25) / 2);
}

TEST(PrCurve, RejectsBadInput) {
  EXPECT_FALSE(core::precisionRecall({1, 2}, {1}).ok());
  EXPECT_FALSE(core::precisionRecall({}, {}).ok());
  EXPECT_FALSE(core::precisionRecall({std::numeric_limits<float>::quiet_NaN()}, {1}).ok());
}

TEST(Confusion, CountsAtAThreshold) {
  const std::vector<float> s = {0.9f, 0.8f, 0.8f, 0.4f, 0.4f, 0.1f};
  const std::vector<uint8_t> y = {1, 0, 1, 0, 0, 1};
  auto c = core::confusionAt(s, y, 0.8);
  EXPECT_EQ(c.tp, 2u);
  EXPECT_EQ(c.fp, 1u);
  EXPECT_EQ(c.fn, 1u);
  EXPECT_EQ(c.tn, 2u);
}

}  // namespace
