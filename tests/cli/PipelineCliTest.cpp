// End-to-end: features, train, predict and evaluate on small labelled toy scenes. Guards against
// the CLI printing numbers other than core's (and core's being wrong: an independent AP and AUC
// computed here from the definition), and against predict ignoring the model's preprocessing.

#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <utility>

#include "CliRunner.h"
#include "TestSupport.h"
#include "ToyPepper.h"
#include "peduncle/core/detector/BatchPredictor.h"
#include "peduncle/core/eval/Evaluate.h"
#include "peduncle/core/features/PreparedCloud.h"
#include "peduncle/core/io/CloudIO.h"

using namespace peduncle;
using peduncle::test::TempDir;

namespace {

/// Average precision and the trapezoidal PR AUC from their definitions, independent of
/// core/eval: group equal scores, walk thresholds from the highest down; AP sums
/// (R_k - R_{k-1}) P_k, the AUC adds trapezoids from (recall 0, precision 1) on.
std::pair<double, double> referenceApAndAuc(const std::vector<float>& scores,
                                            const std::vector<uint32_t>& labels) {
  std::vector<std::pair<float, bool>> rows;
  std::size_t positives = 0;
  for (std::size_t i = 0; i < scores.size(); ++i)
    if (labels[i] != 0) {
      rows.push_back({scores[i], labels[i] == 2});
      positives += labels[i] == 2;
    }
  std::sort(rows.begin(), rows.end(),
            [](const auto& a, const auto& b) { return a.first > b.first; });
  double ap = 0, auc = 0, lastRecall = 0, lastPrecision = 1;
  std::size_t tp = 0, taken = 0;
  for (std::size_t i = 0; i < rows.size();) {
    std::size_t j = i;
    while (j < rows.size() && rows[j].first == rows[i].first) {
      tp += rows[j].second;
      ++j;
    }
    taken = j;
    const double recall = double(tp) / double(positives), precision = double(tp) / double(taken);
    ap += (recall - lastRecall) * precision;
    auc += (recall - lastRecall) * (precision + lastPrecision) / 2;
    lastRecall = recall;
    lastPrecision = precision;
    i = j;
  }
  return {ap, auc};
}

class PipelineCli : public ::testing::Test {
 protected:
  void SetUp() override {
    for (uint32_t s = 1; s <= 3; ++s) {
      clouds.push_back(dir.file("toy" + std::to_string(s) + ".ply"));
      ASSERT_TRUE(core::writeCloud(clouds.back(), test::toyPepper(s, s == 3)).ok());
    }
    model = dir.file("toy.model");
  }
  std::string trainModel(const std::string& extra = "") {
    auto r = test::runCli("train --json --out " + test::quote(model) + " " +
                          test::quote(clouds[0]) + " " + test::quote(clouds[1]) + " " + extra);
    EXPECT_EQ(r.code, 0) << r.err;
    return r.out;
  }
  TempDir dir;
  std::vector<std::string> clouds;
  std::string model;
};

TEST_F(PipelineCli, TrainPrintsTheJsonContract) {
  const auto j = nlohmann::json::parse(trainModel());
  EXPECT_GT(j.at("support_vectors").get<int>(), 0);
  EXPECT_GT(j.at("train_points").get<int>(), 1000);
  EXPECT_TRUE(j.at("seconds").is_number_float()) << j.at("seconds");
  EXPECT_EQ(j.at("kernel"), "rbf");
  EXPECT_DOUBLE_EQ(j.at("gamma").get<double>(), 0.01);
  EXPECT_DOUBLE_EQ(j.at("C").get<double>(), 100.0);
  auto loaded = core::Model::load(model);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message();
  EXPECT_EQ(loaded.value().supportVectors(), j["support_vectors"].get<std::size_t>());
  EXPECT_EQ(loaded.value().training.clouds.size(), 2u);
}

TEST_F(PipelineCli, ProbabilityFlagStoresPlattProbabilities) {
  trainModel("--probability");
  auto m = core::Model::load(model);
  ASSERT_TRUE(m.ok()) << m.error().message();
  EXPECT_TRUE(m.value().params.probability);
  ASSERT_TRUE(m.value().hasProbabilities());
  auto p = core::prepareCloud(clouds[2], m.value().preprocess, m.value().features).value();
  // Peduncle points of the unseen cloud are likelier peduncle than the others.
  double pos = 0, neg = 0;
  std::size_t np = 0, nn = 0;
  for (Eigen::Index i = 0; i < p.features.rows(); ++i) {
    const uint32_t l = p.cloud.labels()[static_cast<std::size_t>(i)];
    if (l == 0)
      continue;
    const double prob = m.value().peduncleProbability(p.features.values.row(i).data());
    ASSERT_TRUE(prob >= 0 && prob <= 1) << prob;
    (l == 2 ? pos : neg) += prob;
    (l == 2 ? np : nn) += 1;
  }
  ASSERT_GT(np, 0u);
  ASSERT_GT(nn, 0u);
  EXPECT_GT(pos / double(np), neg / double(nn) + 0.3);
}

TEST_F(PipelineCli, EvaluateMatchesCoreOnTheSamePoints) {
  trainModel();
  auto r = test::runCli("evaluate --json --by cloud --model " + test::quote(model) + " " +
                        test::quote(clouds[2]) + " " + test::quote(clouds[1]) + " --report " +
                        test::quote(dir.file("report")));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"auc_pr", "average_precision", "points", "positives", "best_f1",
                          "threshold_at_best_f1", "groups"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["groups"].size(), 2u);
  EXPECT_TRUE(j["groups"].contains("toy3.ply"));
  // The same numbers straight from core.
  auto m = core::Model::load(model).value();
  core::BatchPredictor predictor(m);
  core::LabelledScores all;
  for (const auto& c : {clouds[2], clouds[1]}) {
    auto p = core::prepareCloud(c, m.preprocess, m.features).value();
    all.append(predictor.decision(p.features), p.cloud.labels());
  }
  const auto s = core::summarise(all).value();
  EXPECT_NEAR(j["auc_pr"].get<double>(), s.curve.aucPr, 1e-12);
  EXPECT_NEAR(j["average_precision"].get<double>(), s.curve.averagePrecision, 1e-12);
  EXPECT_EQ(j["points"].get<std::size_t>(), s.points);
  EXPECT_EQ(j["positives"].get<std::size_t>(), s.positives);
  EXPECT_GT(s.curve.aucPr, 0.8);  // the toy problem is learnable
  // One number that does not come from core/eval: AP and AUC recomputed from the definition.
  std::vector<float> scores;
  std::vector<uint32_t> labels;
  for (const auto& c : {clouds[2], clouds[1]}) {
    auto p = core::prepareCloud(c, m.preprocess, m.features).value();
    const auto d = predictor.decision(p.features);
    scores.insert(scores.end(), d.begin(), d.end());
    labels.insert(labels.end(), p.cloud.labels().begin(), p.cloud.labels().end());
  }
  const auto [ap, auc] = referenceApAndAuc(scores, labels);
  EXPECT_NEAR(j["average_precision"].get<double>(), ap, 1e-9);
  EXPECT_NEAR(j["auc_pr"].get<double>(), auc, 1e-9);
  EXPECT_EQ(j["positives"].get<std::size_t>(),
            static_cast<std::size_t>(std::count(labels.begin(), labels.end(), 2u)));
  EXPECT_EQ(j["points"].get<std::size_t>(),
            labels.size() - static_cast<std::size_t>(std::count(labels.begin(), labels.end(), 0u)));
  const std::string png = test::readBytes(dir.file("report/pr.png"));
  ASSERT_GT(png.size(), 1000u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  const std::string csv = test::readBytes(dir.file("report/pr.csv"));
  EXPECT_EQ(csv.rfind("threshold,precision,recall\n", 0), 0u);
}

TEST_F(PipelineCli, PredictWritesScoresAndPredictedLabels) {
  trainModel();
  const std::string out = dir.file("scored.pcd");
  auto r = test::runCli("predict --json --threshold 0.5 --model " + test::quote(model) + " --in " +
                        test::quote(clouds[2]) + " --out " + test::quote(out));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  auto scored = core::readCloud(out);
  ASSERT_TRUE(scored.ok()) << scored.error().message();
  const auto& c = scored.value().cloud;
  ASSERT_TRUE(c.hasScores());
  EXPECT_EQ(c.size(), j["points"].get<std::size_t>());
  std::size_t above = 0;
  for (float s : c.scores())
    above += s >= 0.5f;
  EXPECT_EQ(above, j["predicted_peduncle"].get<std::size_t>());
  const auto& fields = scored.value().info.fields;
  EXPECT_NE(std::find(fields.begin(), fields.end(), "predicted"), fields.end());
}

TEST_F(PipelineCli, FeaturesCsvHasOneRowPerPreprocessedPoint) {
  const std::string csv = dir.file("f.csv");
  auto r = test::runCli("features --in " + test::quote(clouds[0]) + " --out " + test::quote(csv) +
                        " --voxel 0.004 --sor off");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string text = test::readBytes(csv);
  const auto header = text.substr(0, text.find('\n'));
  EXPECT_EQ(header.rfind("x,y,z,label,h,s,v,fpfh_0,", 0), 0u) << header;
  EXPECT_NE(header.find("fpfh_32"), std::string::npos);
  core::PreprocessConfig pre;
  pre.voxelLeaf = 0.004;
  pre.sorEnabled = false;
  const auto expected =
      core::preprocess(core::readCloud(clouds[0]).value().cloud, pre).value().cloud.size();
  EXPECT_EQ(static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')), expected + 1);
}

TEST_F(PipelineCli, ModelRecordsPreprocessingAndPredictAppliesIt) {
  trainModel("--voxel 0.005 --sor off --kernel linear --C 1 --standardise");
  auto m = core::Model::load(model);
  ASSERT_TRUE(m.ok());
  EXPECT_DOUBLE_EQ(m.value().preprocess.voxelLeaf, 0.005);
  EXPECT_FALSE(m.value().preprocess.sorEnabled);
  EXPECT_TRUE(m.value().scaling.enabled());
  auto r = test::runCli("predict --json --model " + test::quote(model) + " --in " +
                        test::quote(clouds[2]) + " --out " + test::quote(dir.file("s.ply")));
  ASSERT_EQ(r.code, 0) << r.err;
  core::PreprocessConfig pre;
  pre.voxelLeaf = 0.005;
  pre.sorEnabled = false;
  const auto expected =
      core::preprocess(core::readCloud(clouds[2]).value().cloud, pre).value().cloud.size();
  EXPECT_EQ(nlohmann::json::parse(r.out)["points"].get<std::size_t>(), expected);
  EXPECT_EQ(nlohmann::json::parse(r.out)["predictor"], "linear");
}

TEST_F(PipelineCli, BadInputsExitTwoWithTheReason) {
  test::writeBytes(dir.file("fake.model"), "not a model\n");
  auto bad = test::runCli("predict --model " + test::quote(dir.file("fake.model")) + " --in " +
                          test::quote(clouds[0]) + " --out " + test::quote(dir.file("o.ply")));
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("fake.model"), std::string::npos);
  EXPECT_NE(bad.err.find("not a Peduncle Studio model"), std::string::npos) << bad.err;

  core::LabeledCloud unlabelled = test::toyPepper(9);
  for (auto& l : unlabelled.labels())
    l = 0;
  ASSERT_TRUE(core::writeCloud(dir.file("unlabelled.ply"), unlabelled).ok());
  auto none = test::runCli("train --out " + test::quote(model) + " " +
                           test::quote(dir.file("unlabelled.ply")));
  EXPECT_EQ(none.code, 2);
  EXPECT_NE(none.err.find("unlabelled.ply"), std::string::npos) << none.err;
  EXPECT_NE(none.err.find("both peduncle and non-peduncle"), std::string::npos) << none.err;
  EXPECT_FALSE(std::filesystem::exists(model));

  trainModel();
  auto evalNone = test::runCli("evaluate --model " + test::quote(model) + " " +
                               test::quote(dir.file("unlabelled.ply")));
  EXPECT_EQ(evalNone.code, 2);
  EXPECT_NE(evalNone.err.find("no labelled points"), std::string::npos) << evalNone.err;

  auto usage = test::runCli("train --out " + test::quote(model) + " --kernel cubic " +
                            test::quote(clouds[0]));
  EXPECT_EQ(usage.code, 1);
  EXPECT_NE(usage.err.find("unknown kernel 'cubic'"), std::string::npos);
  auto badSor = test::runCli("features --in a.ply --out b.csv --sor 5");
  EXPECT_EQ(badSor.code, 1);
  EXPECT_NE(badSor.err.find("--sor: expected K:STD (for example 50:1.0) or off, got '5'"),
            std::string::npos)
      << badSor.err;
  auto badFeatures = test::runCli("features --in a.ply --out b.csv --features hsv,sift");
  EXPECT_EQ(badFeatures.code, 1);
  EXPECT_NE(badFeatures.err.find("--features: unknown feature 'sift' (known: "), std::string::npos)
      << badFeatures.err;
}

}  // namespace
