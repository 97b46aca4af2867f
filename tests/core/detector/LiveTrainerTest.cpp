// Guards against live mode training with settings other than liveConfig(), scoring a wrong
// number of points, fits that ignore the cap or the cached features, and unsafe concurrent
// retrains.
#include <gtest/gtest.h>

#include <algorithm>
#include <thread>

#include "peduncle/core/cloud/LabelSchema.h"
#include "peduncle/core/detector/BatchPredictor.h"
#include "peduncle/core/detector/LiveTrainer.h"
#include "peduncle/core/detector/NamedConfig.h"
#include "peduncle/core/eval/Evaluate.h"
#include "peduncle/core/synth/Synth.h"

using namespace peduncle;

namespace {

/// A synthetic pepper with the labelled points left of the calyx centre painted; the labelled
/// points right of it are held out.
struct PaintedPepper {
  core::LabeledCloud cloud;
  std::vector<uint32_t> painted;
  std::vector<uint8_t> heldOut;
  PaintedPepper() {
    core::SynthParams params;
    params.seed = 31;
    params.trip = 2;  // harsher light and more clutter than trip 1
    params.clutter = core::Clutter::High;
    core::SynthTruth truth;
    cloud = core::generatePepperCloud(params, &truth);
    painted.assign(cloud.size(), core::kUnlabelled);
    heldOut.assign(cloud.size(), 0);
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      if (cloud.labels()[i] == core::kUnlabelled)
        continue;
      if (cloud.positions()[i].x() < truth.calyxCentre.x())
        painted[i] = cloud.labels()[i];
      else
        heldOut[i] = 1;
    }
  }
};

const PaintedPepper& pepper() {
  static const PaintedPepper p;
  return p;
}

/// Built from the paper's configuration: the trainer applies liveConfig() itself.
const core::LiveTrainer& trainer() {
  static const core::LiveTrainer t(pepper().cloud, core::DetectorConfig{});
  return t;
}

std::vector<uint32_t> without(std::vector<uint32_t> labels, uint32_t id) {
  std::replace(labels.begin(), labels.end(), id, uint32_t(core::kUnlabelled));
  return labels;
}

TEST(LiveTrainer, TrainsWithTheLiveConfigurationOfTheGivenOne) {
  const auto& t = trainer();
  ASSERT_TRUE(t.ready()) << t.error();
  EXPECT_FALSE(t.cancelled());
  EXPECT_EQ(t.size(), pepper().cloud.size());
  EXPECT_EQ(t.features().cols(), 36);
  EXPECT_FALSE(t.config().train.standardise);
  EXPECT_DOUBLE_EQ(t.config().train.svm.gamma, 0.001);
  EXPECT_DOUBLE_EQ(t.config().train.svm.C, 10.0);
  EXPECT_FALSE(t.config().preprocess.sorEnabled);
  EXPECT_EQ(t.config().preprocess.voxelLeaf, 0.0);
  // The best configuration keeps its features and standardisation.
  const auto best = core::LiveTrainer::liveConfig(core::namedConfig("best").value());
  EXPECT_TRUE(best.features == core::namedConfig("best").value().features);
  EXPECT_TRUE(best.train.standardise);
  EXPECT_DOUBLE_EQ(best.train.svm.gamma, 0.005);
  EXPECT_DOUBLE_EQ(best.train.svm.C, 1.0);
}

TEST(LiveTrainer, ScoresEveryPointAndReturnsTheModel) {
  const auto& t = trainer();
  ASSERT_TRUE(t.ready()) << t.error();
  const auto r = t.retrain(pepper().painted);
  ASSERT_TRUE(r.trained) << r.message;
  EXPECT_EQ(r.scores.size(), pepper().cloud.size());
  EXPECT_TRUE(
      std::all_of(r.scores.begin(), r.scores.end(), [](float s) { return std::isfinite(s); }));
  EXPECT_GT(r.positives, 0u);
  EXPECT_GT(r.supportVectors, 0u);
  EXPECT_EQ(r.trainPoints, std::min(r.labelledPoints, core::LiveTrainer::kDefaultMaxSamples));
  // The model is the one that scored, records no preprocessing, and can be used again.
  ASSERT_TRUE(r.model);
  EXPECT_EQ(r.model->supportVectors(), r.supportVectors);
  EXPECT_FALSE(r.model->preprocess.sorEnabled);
  EXPECT_EQ(r.model->preprocess.voxelLeaf, 0.0);
  EXPECT_TRUE(r.model->features == t.config().features);
  EXPECT_EQ(core::BatchPredictor(*r.model).decision(t.features()), r.scores);
}

TEST(LiveTrainer, HeldOutPointsRankWellAboveThePositiveRate) {
  const auto r = trainer().retrain(pepper().painted);
  ASSERT_TRUE(r.trained) << r.message;
  std::vector<float> scores;
  std::vector<uint8_t> positive;
  for (std::size_t i = 0; i < pepper().cloud.size(); ++i)
    if (pepper().heldOut[i]) {
      scores.push_back(r.scores[i]);
      positive.push_back(pepper().cloud.labels()[i] == core::kPeduncle);
    }
  const auto curve = core::precisionRecall(scores, positive).value();
  const double base = double(curve.positives) / double(curve.points);
  ASSERT_GT(curve.positives, 20u);
  EXPECT_GT(curve.aucPr, base + 0.3) << "positive rate " << base;
  EXPECT_GT(curve.averagePrecision, base + 0.3) << "positive rate " << base;
}

TEST(LiveTrainer, MaxSamplesCapsTheFittedPointsStratified) {
  const auto r = trainer().retrain(pepper().painted, 400);
  ASSERT_TRUE(r.trained) << r.message;
  EXPECT_GT(r.labelledPoints, 400u);
  EXPECT_NEAR(double(r.trainPoints), 400.0, 1.0);
  EXPECT_GT(r.positives, 0u);
  EXPECT_EQ(r.scores.size(), pepper().cloud.size());
}

TEST(LiveTrainer, NoPositivesOrNoNegativesTrainNothingAndSayWhy) {
  const auto& t = trainer();
  auto r = t.retrain(without(pepper().painted, core::kPeduncle));
  EXPECT_FALSE(r.trained);
  EXPECT_FALSE(r.cancelled);
  EXPECT_TRUE(r.scores.empty());
  EXPECT_FALSE(r.model);
  EXPECT_EQ(r.message, "paint some peduncle points first");
  r = t.retrain(std::vector<uint32_t>(t.size(), core::kUnlabelled));
  EXPECT_FALSE(r.trained);
  EXPECT_EQ(r.message, "paint some peduncle points first");
  r = t.retrain(without(without(pepper().painted, core::kPepper), core::kOtherPlant));
  EXPECT_FALSE(r.trained);
  EXPECT_NE(r.message.find("pepper or other-plant"), std::string::npos) << r.message;
  r = t.retrain(std::vector<uint32_t>(3, core::kPeduncle));
  EXPECT_FALSE(r.trained);
  EXPECT_NE(r.message.find("3 labels for"), std::string::npos) << r.message;
}

TEST(LiveTrainer, CancelStopsRetrainAndFeatures) {
  const auto& t = trainer();
  core::Progress progress([&](double, const std::string&) {});
  progress.cancel();
  const auto r = t.retrain(pepper().painted, core::LiveTrainer::kDefaultMaxSamples, &progress);
  EXPECT_FALSE(r.trained);
  EXPECT_TRUE(r.cancelled);
  EXPECT_EQ(r.message, "cancelled");
  EXPECT_TRUE(r.scores.empty());

  // Cancelled from the sink at the first report, the way a GUI's Cancel button lands.
  core::Progress* self = nullptr;
  core::Progress midway([&](double, const std::string&) { self->cancel(); });
  self = &midway;
  const auto m = t.retrain(pepper().painted, core::LiveTrainer::kDefaultMaxSamples, &midway);
  EXPECT_FALSE(m.trained);
  EXPECT_TRUE(m.cancelled);

  // The trainer itself is unaffected: the next retrain works.
  EXPECT_TRUE(t.retrain(pepper().painted).trained);

  core::Progress early;
  early.cancel();
  const core::LiveTrainer none(pepper().cloud, core::DetectorConfig{}, &early);
  EXPECT_TRUE(none.cancelled());
  EXPECT_FALSE(none.ready());
  ASSERT_TRUE(none.failure().has_value());
  EXPECT_EQ(none.failure()->kind, core::ErrorKind::Cancelled);
  const auto n = none.retrain(pepper().painted);
  EXPECT_FALSE(n.trained);
  EXPECT_TRUE(n.cancelled);
  EXPECT_FALSE(n.message.empty());
}

TEST(LiveTrainer, AnEmptyCloudTrainsNothing) {
  const core::LiveTrainer t(core::LabeledCloud{}, core::DetectorConfig{});
  EXPECT_EQ(t.size(), 0u);
  const auto r = t.retrain({});
  EXPECT_FALSE(r.trained);
  EXPECT_FALSE(r.message.empty());
}

TEST(LiveTrainer, ConcurrentRetrainsGiveTheSequentialScores) {
  const auto& t = trainer();
  const auto reference = t.retrain(pepper().painted, 1500);
  ASSERT_TRUE(reference.trained) << reference.message;
  core::LiveTrainer::Result a, b;
  std::thread ta([&] { a = t.retrain(pepper().painted, 1500); });
  std::thread tb([&] { b = t.retrain(pepper().painted, 1500); });
  ta.join();
  tb.join();
  ASSERT_TRUE(a.trained && b.trained);
  EXPECT_EQ(a.scores, reference.scores);
  EXPECT_EQ(b.scores, reference.scores);
}

TEST(LiveTrainer, OtherTrainingOptionsUseTheCachedFeatures) {
  const auto& t = trainer();
  core::TrainOptions paper;  // the paper's unscaled RBF, gamma 0.01, C 100
  paper.maxSamples = 1000;
  const auto r = t.retrain(pepper().painted, paper);
  ASSERT_TRUE(r.trained) << r.message;
  EXPECT_FALSE(r.model->scaling.enabled());
  EXPECT_DOUBLE_EQ(r.model->params.C, 100.0);
  EXPECT_EQ(r.scores.size(), t.size());
}

}  // namespace
