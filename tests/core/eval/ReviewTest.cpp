// Guards against review outcomes that disagree with the labels and threshold or the confusion
// counts, and false-positive clusters that merge, split or order wrongly.
#include <gtest/gtest.h>

#include <random>
#include <stdexcept>

#include "TestSupport.h"
#include "peduncle/core/cloud/LabelSchema.h"
#include "peduncle/core/eval/Evaluate.h"
#include "peduncle/core/eval/Review.h"

using namespace peduncle;
using core::Outcome;

namespace {

/// Scores for a makeCloud() cloud (labels 0..3 in turn), plus two foreign ids that must count
/// as unlabelled like 0.
struct Scored {
  core::LabeledCloud cloud = test::makeCloud(2000, false, 11);
  std::vector<float> scores;
  Scored() {
    cloud.labels()[5] = 7;
    cloud.labels()[9] = 42;
    std::mt19937 rng(3);
    std::normal_distribution<float> g(0.0f, 1.0f);
    for (uint32_t l : cloud.labels())
      scores.push_back(g(rng) + (l == core::kPeduncle ? 1.0f : 0.0f));
  }
  core::Confusion reference(double threshold) const {
    core::LabelledScores labelled;
    labelled.append(scores, cloud.labels());
    return core::confusionAt(labelled.scores, labelled.positive, threshold);
  }
};

void expectSame(const core::Confusion& a, const core::Confusion& b) {
  EXPECT_EQ(a.tp, b.tp);
  EXPECT_EQ(a.fp, b.fp);
  EXPECT_EQ(a.fn, b.fn);
  EXPECT_EQ(a.tn, b.tn);
}

/// Positions, labels and scores given point by point; colours do not matter here.
core::LabeledCloud pointsAt(const std::vector<Eigen::Vector3f>& positions, uint32_t label) {
  core::LabeledCloud c;
  for (const auto& p : positions)
    c.addPoint(p, core::Rgb{0, 0, 0}, label);
  return c;
}

/// A small cube of points with 2 mm spacing, `side` points per edge, at `corner`.
std::vector<Eigen::Vector3f> blob(const Eigen::Vector3f& corner, int side) {
  std::vector<Eigen::Vector3f> out;
  for (int x = 0; x < side; ++x)
    for (int y = 0; y < side; ++y)
      for (int z = 0; z < side; ++z)
        out.push_back(corner + 0.002f * Eigen::Vector3f(float(x), float(y), float(z)));
  return out;
}

TEST(Review, OutcomesFollowLabelsAndThreshold) {
  const Scored s;
  const auto outcomes = core::outcomesAt(s.cloud, s.scores, 0.5);
  ASSERT_EQ(outcomes.size(), s.cloud.size());
  for (std::size_t i = 0; i < outcomes.size(); ++i) {
    const uint32_t l = s.cloud.labels()[i];
    const bool predicted = s.scores[i] >= 0.5f;
    if (l == core::kPeduncle)
      EXPECT_EQ(outcomes[i], predicted ? Outcome::TruePositive : Outcome::FalseNegative) << i;
    else if (l == core::kPepper || l == core::kOtherPlant)
      EXPECT_EQ(outcomes[i], predicted ? Outcome::FalsePositive : Outcome::TrueNegative) << i;
    else
      EXPECT_EQ(outcomes[i], Outcome::Unlabelled) << i;
  }
  EXPECT_EQ(outcomes[5], Outcome::Unlabelled);  // foreign id 7
  EXPECT_EQ(outcomes[9], Outcome::Unlabelled);  // foreign id 42
  EXPECT_EQ(outcomes[0], Outcome::Unlabelled);  // label 0
}

TEST(Review, CountsEqualConfusionAtOverTheLabelledPoints) {
  const Scored s;
  for (double t : {-10.0, -0.5, 0.0, 0.37, 1.0, 10.0}) {
    SCOPED_TRACE(t);
    const auto counts = core::countOutcomes(core::outcomesAt(s.cloud, s.scores, t));
    expectSame(counts, s.reference(t));
    EXPECT_EQ(counts.tp + counts.fp + counts.fn + counts.tn, 1500u - 2u);  // 3 of 4, minus 7, 42
  }
}

TEST(Review, RaisingTheThresholdMovesPredictionsToNegative) {
  const Scored s;
  const auto low = core::countOutcomes(core::outcomesAt(s.cloud, s.scores, -0.5));
  const auto high = core::countOutcomes(core::outcomesAt(s.cloud, s.scores, 0.5));
  EXPECT_LT(high.tp, low.tp);
  EXPECT_LT(high.fp, low.fp);
  EXPECT_GT(high.fn, low.fn);
  EXPECT_GT(high.tn, low.tn);
  EXPECT_EQ(high.tp + high.fn, low.tp + low.fn);  // the positives stay the positives
  EXPECT_EQ(high.fp + high.tn, low.fp + low.tn);
  // Below every score all is predicted peduncle; above every score nothing is.
  const auto all = core::countOutcomes(core::outcomesAt(s.cloud, s.scores, -1e9));
  EXPECT_EQ(all.fn + all.tn, 0u);
  const auto none = core::countOutcomes(core::outcomesAt(s.cloud, s.scores, 1e9));
  EXPECT_EQ(none.tp + none.fp, 0u);
  // At a score itself the point is predicted positive (>=).
  core::LabeledCloud one = pointsAt({Eigen::Vector3f(0, 0, 0.4f)}, core::kPeduncle);
  EXPECT_EQ(core::outcomesAt(one, {0.25f}, 0.25)[0], Outcome::TruePositive);
}

TEST(Review, OutcomesRefuseScoresOfAnotherSize) {
  const Scored s;
  EXPECT_THROW(core::outcomesAt(s.cloud, std::vector<float>(3), 0.0), std::invalid_argument);
  EXPECT_TRUE(core::outcomesAt(core::LabeledCloud{}, {}, 0.0).empty());
}

/// Two separated blobs of false positives (a large one with lower scores, a small one with
/// higher scores), a tiny group of 2, and true negatives between them.
struct Blobs {
  core::LabeledCloud cloud;
  std::vector<float> scores;
  std::vector<uint32_t> large, small, tiny;
  Blobs() {
    auto add = [&](const std::vector<Eigen::Vector3f>& points, uint32_t label, float score,
                   std::vector<uint32_t>* indices) {
      for (const auto& p : points) {
        if (indices)
          indices->push_back(static_cast<uint32_t>(cloud.size()));
        cloud.addPoint(p, core::Rgb{0, 0, 0}, label);
        scores.push_back(score);
      }
    };
    // Interleave so cluster indices are not simply contiguous ranges.
    add(blob({0.0f, 0.0f, 0.4f}, 3), core::kOtherPlant, -2.0f, nullptr);  // true negatives
    add(blob({0.1f, 0.0f, 0.4f}, 4), core::kOtherPlant, 0.5f, &large);    // 64 FP, mean 0.5
    add(blob({0.0f, 0.1f, 0.4f}, 2), core::kPepper, 2.0f, &small);        // 8 FP, mean 2
    add({{-0.1f, 0.0f, 0.4f}, {-0.1f, 0.002f, 0.4f}}, core::kPepper, 3.0f, &tiny);
    add(blob({0.3f, 0.0f, 0.4f}, 2), core::kPeduncle, -1.0f, nullptr);  // 8 FN
  }
  std::vector<Outcome> outcomes() const { return core::outcomesAt(cloud, scores, 0.0); }
};

TEST(Review, TwoSeparatedBlobsOfFalsePositivesGiveTwoClusters) {
  const Blobs b;
  core::ClusterParams params;
  params.tolerance = 0.003f;
  params.minPoints = 3;
  const auto clusters =
      core::clusterOutcomes(b.cloud, b.scores, b.outcomes(), Outcome::FalsePositive, params);
  ASSERT_EQ(clusters.size(), 2u);  // the tiny pair is dropped by minPoints
  EXPECT_EQ(clusters[0].indices, b.large);
  EXPECT_EQ(clusters[1].indices, b.small);
  EXPECT_NEAR(clusters[0].meanScore, 0.5, 1e-9);
  EXPECT_NEAR(clusters[0].maxScore, 0.5, 1e-9);
  EXPECT_NEAR(clusters[1].meanScore, 2.0, 1e-9);
  EXPECT_TRUE(clusters[0].centroid.isApprox(Eigen::Vector3f(0.103f, 0.003f, 0.403f), 1e-4f));
  EXPECT_TRUE(clusters[0].bounds.min().isApprox(Eigen::Vector3f(0.1f, 0.0f, 0.4f), 1e-5f));
  EXPECT_TRUE(clusters[0].bounds.max().isApprox(Eigen::Vector3f(0.106f, 0.006f, 0.406f), 1e-5f));

  params.order = core::ClusterOrder::ByMeanScore;
  const auto byScore =
      core::clusterOutcomes(b.cloud, b.scores, b.outcomes(), Outcome::FalsePositive, params);
  ASSERT_EQ(byScore.size(), 2u);
  EXPECT_EQ(byScore[0].indices, b.small);  // the most confident false positives first
  EXPECT_EQ(byScore[1].indices, b.large);
}

TEST(Review, MinPointsDropsTinyClustersAndMaxPointsLargeOnes) {
  const Blobs b;
  core::ClusterParams params;
  params.tolerance = 0.003f;
  params.minPoints = 1;
  auto clusters =
      core::clusterOutcomes(b.cloud, b.scores, b.outcomes(), Outcome::FalsePositive, params);
  ASSERT_EQ(clusters.size(), 3u);
  EXPECT_EQ(clusters[2].indices, b.tiny);
  params.minPoints = 9;
  clusters = core::clusterOutcomes(b.cloud, b.scores, b.outcomes(), Outcome::FalsePositive, params);
  ASSERT_EQ(clusters.size(), 1u);
  EXPECT_EQ(clusters[0].indices, b.large);
  params.minPoints = 1;
  params.maxPoints = 10;
  clusters = core::clusterOutcomes(b.cloud, b.scores, b.outcomes(), Outcome::FalsePositive, params);
  ASSERT_EQ(clusters.size(), 2u);
  EXPECT_EQ(clusters[0].indices, b.small);
  EXPECT_EQ(clusters[1].indices, b.tiny);
}

TEST(Review, FalseNegativesOrderLowestMeanScoreFirst) {
  Blobs b;
  // A second group of false negatives, further below the threshold.
  for (const auto& p : blob({0.3f, 0.2f, 0.4f}, 2)) {
    b.cloud.addPoint(p, core::Rgb{0, 0, 0}, core::kPeduncle);
    b.scores.push_back(-4.0f);
  }
  core::ClusterParams params;
  params.tolerance = 0.003f;
  params.order = core::ClusterOrder::ByMeanScore;
  const auto clusters =
      core::clusterOutcomes(b.cloud, b.scores, b.outcomes(), Outcome::FalseNegative, params);
  ASSERT_EQ(clusters.size(), 2u);
  EXPECT_DOUBLE_EQ(clusters[0].meanScore, -4.0);
  EXPECT_DOUBLE_EQ(clusters[1].meanScore, -1.0);
  EXPECT_EQ(clusters[0].indices.size(), 8u);
}

TEST(Review, EmptyInputGivesNoClusters) {
  const core::LabeledCloud empty;
  EXPECT_TRUE(core::clusterOutcomes(empty, {}, {}, Outcome::FalsePositive).empty());
  // A cloud without any point of that outcome.
  const Blobs b;
  const auto none = core::outcomesAt(b.cloud, b.scores, 1e9);  // nothing predicted peduncle
  EXPECT_TRUE(core::clusterOutcomes(b.cloud, b.scores, none, Outcome::FalsePositive).empty());
}

TEST(Review, ClusteringRefusesBadArguments) {
  const Blobs b;
  const auto outcomes = b.outcomes();
  EXPECT_THROW(core::clusterOutcomes(b.cloud, b.scores, {}, Outcome::FalsePositive),
               std::invalid_argument);
  EXPECT_THROW(core::clusterOutcomes(b.cloud, {}, outcomes, Outcome::FalsePositive),
               std::invalid_argument);
  EXPECT_THROW(core::clusterOutcomes(b.cloud, b.scores, outcomes, Outcome::Unlabelled),
               std::invalid_argument);
  core::ClusterParams zero;
  zero.tolerance = 0;
  EXPECT_THROW(core::clusterOutcomes(b.cloud, b.scores, outcomes, Outcome::FalsePositive, zero),
               std::invalid_argument);
}

}  // namespace

TEST(Review, OutcomesFollowTheRolesOfAUsersSchema) {
  // Five classes: fruit 11, peduncle 12, leaf 13, stem 14, background 15 (ignored), target
  // peduncle; 9 is outside the schema.
  auto schema = core::LabelSchema::fromJson(
      R"([{"id": 11, "name": "fruit"}, {"id": 12, "name": "peduncle"}, {"id": 13, "name": "leaf"},
          {"id": 14, "name": "stem"}, {"id": 15, "name": "background"}])",
      "labels.json");
  ASSERT_TRUE(schema.ok());
  auto roles = schema.value().roles("peduncle", {"background"});
  ASSERT_TRUE(roles.ok());
  core::LabeledCloud cloud = test::makeCloud(600, false, 5);
  const uint32_t ids[] = {0, 9, 11, 12, 13, 14, 15, 2};
  for (std::size_t i = 0; i < cloud.size(); ++i)
    cloud.labels()[i] = ids[i % 8];
  std::vector<float> scores(cloud.size());
  for (std::size_t i = 0; i < scores.size(); ++i)
    scores[i] = (i % 3 == 0) ? 1.0f : -1.0f;
  const auto out = core::outcomesAt(cloud, scores, 0.0, roles.value());
  core::LabelledScores labelled;
  labelled.append(scores, cloud.labels(), roles.value());
  expectSame(core::countOutcomes(out), core::confusionAt(labelled.scores, labelled.positive, 0.0));
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const uint32_t l = cloud.labels()[i];
    const bool predicted = scores[i] >= 0;
    if (l == 12)
      EXPECT_EQ(out[i], predicted ? Outcome::TruePositive : Outcome::FalseNegative) << i;
    else if (l == 11 || l == 13 || l == 14)
      EXPECT_EQ(out[i], predicted ? Outcome::FalsePositive : Outcome::TrueNegative) << i;
    else  // 0, 9 outside, 15 ignored, and the paper's 2, which this schema does not have
      EXPECT_EQ(out[i], Outcome::Unlabelled) << i << " label " << l;
  }
  // The paper's roles (the default) on the same cloud: only 2 is positive, nothing negative.
  const auto paper = core::outcomesAt(cloud, scores, 0.0);
  for (std::size_t i = 0; i < cloud.size(); ++i)
    EXPECT_EQ(paper[i] != Outcome::Unlabelled, cloud.labels()[i] == 2) << i;
}
