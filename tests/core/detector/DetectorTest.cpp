// Guards against scores that do not map back to every input point through its voxel, an
// evaluation that differs from the file path's, and a lost cancel.
#include <gtest/gtest.h>

#include <cmath>

#include "TestSupport.h"
#include "ToyPepper.h"
#include "peduncle/core/detector/Detector.h"
#include "peduncle/core/io/CloudIO.h"

using namespace peduncle;

namespace {

core::TrainOptions quickTraining() {
  core::TrainOptions t;
  t.svm.gamma = 0.01;
  t.svm.C = 10;
  t.standardise = true;
  t.maxSamples = 1500;
  return t;
}

TEST(Detector, CancelledTrainingIsCancelled) {
  const core::PreprocessConfig pre;
  const core::FeatureConfig feat;
  auto train = core::prepareCloud(test::toyPepper(1), "train", pre, feat);
  ASSERT_TRUE(train.ok()) << train.error().message();
  core::Progress cancelled;
  cancelled.cancel();
  auto model = core::trainDetector({&train.value()}, {pre, feat, quickTraining()}, &cancelled);
  ASSERT_FALSE(model.ok());
  EXPECT_TRUE(model.error().isCancelled()) << model.error().message();
  auto scored =
      core::scoreCloud(core::trainDetector({&train.value()}, {pre, feat, quickTraining()}).value(),
                       test::toyPepper(2), "test", &cancelled);
  ASSERT_FALSE(scored.ok());
  EXPECT_TRUE(scored.error().isCancelled()) << scored.error().message();
}

}  // namespace

TEST(Detector, ScoresMapBackToEveryInputPointAndEvaluationAgreesWithTheFilePath) {
  test::TempDir dir;
  const core::PreprocessConfig pre;  // SOR + 3 mm voxels: the point set changes
  const core::FeatureConfig feat;
  auto train = core::prepareCloud(test::toyPepper(1), "train", pre, feat);
  ASSERT_TRUE(train.ok()) << train.error().message();
  auto model = core::trainDetector({&train.value()}, {pre, feat, quickTraining()});
  ASSERT_TRUE(model.ok()) << model.error().message();
  EXPECT_GT(model.value().training.trainAucPr, 0.5);

  const auto cloud = test::toyPepper(2);
  auto scored = core::scoreCloud(model.value(), cloud, "test");
  ASSERT_TRUE(scored.ok()) << scored.error().message();
  const auto& s = scored.value();
  ASSERT_EQ(s.sourceScores.size(), cloud.size());
  ASSERT_EQ(s.scores.size(), s.prepared.cloud.size());
  EXPECT_LT(s.prepared.cloud.size(), cloud.size());  // voxels merged points
  std::size_t removed = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const int32_t out = s.prepared.sourceToOut[i];
    if (out < 0) {
      EXPECT_TRUE(std::isnan(s.sourceScores[i]));
      ++removed;
    } else {
      EXPECT_EQ(s.sourceScores[i], s.scores[static_cast<std::size_t>(out)]);
    }
  }
  EXPECT_LT(removed, cloud.size() / 5);

  // evaluateModel from the file gives what the in-memory path gives.
  const std::string path = dir.file("test.ply");
  ASSERT_TRUE(core::writeCloud(path, cloud).ok());
  auto ev = core::evaluateModel(model.value(), {{path, "red"}}, pre);
  ASSERT_TRUE(ev.ok()) << ev.error().message();
  core::LabelledScores mine;
  mine.append(s.scores, s.prepared.cloud.labels());
  auto summary = core::summarise(mine);
  ASSERT_TRUE(summary.ok());
  EXPECT_DOUBLE_EQ(ev.value().overall.curve.aucPr, summary.value().curve.aucPr);
  EXPECT_EQ(ev.value().overall.points, summary.value().points);
  ASSERT_EQ(ev.value().groups.size(), 1u);
  EXPECT_EQ(ev.value().groups[0].first, "red");
  EXPECT_DOUBLE_EQ(ev.value().groups[0].second.curve.aucPr, summary.value().curve.aucPr);
}

TEST(Detector, EvaluatingUnlabelledCloudsNamesThem) {
  test::TempDir dir;
  const core::PreprocessConfig pre;
  const core::FeatureConfig feat;
  auto train = core::prepareCloud(test::toyPepper(3), "train", pre, feat);
  ASSERT_TRUE(train.ok());
  auto model = core::trainDetector({&train.value()}, {pre, feat, quickTraining()});
  ASSERT_TRUE(model.ok());
  auto cloud = test::toyPepper(4);
  for (auto& l : cloud.labels())
    l = 0;
  const std::string path = dir.file("blank.ply");
  ASSERT_TRUE(core::writeCloud(path, cloud).ok());
  auto ev = core::evaluateModel(model.value(), {{path, ""}}, pre);
  ASSERT_FALSE(ev.ok());
  EXPECT_NE(ev.error().message().find("blank.ply"), std::string::npos);
  EXPECT_NE(ev.error().message().find("no labelled points"), std::string::npos);
}
