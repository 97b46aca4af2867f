// The paper's experiments on a tiny generated dataset: the structure of the result, numbers in
// range and equal to an independent train + evaluateModel, the paper's reference, cancellation.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <set>

#include "TestSupport.h"
#include "TinyPaperDataset.h"
#include "peduncle/core/detector/Detector.h"
#include "peduncle/core/eval/Experiments.h"
#include "peduncle/core/eval/PaperReference.h"
#include "peduncle/core/synth/SynthDataset.h"

using namespace peduncle;
using peduncle::test::TempDir;

namespace {

/// Eight small clouds over both trips and all colours, with the paper's two split names,
/// written once per test process.
struct TinyDataset {
  TempDir dir;
  core::ExperimentsOptions options;
};

const TinyDataset& tinyDataset() {
  static const std::unique_ptr<TinyDataset> data = [] {
    auto d = std::make_unique<TinyDataset>();
    const auto spec = test::tinyPaperDataset(700, core::Clutter::None);
    const auto written = core::writeSynthDataset(spec, d->dir.file("data"));
    EXPECT_TRUE(written.ok()) << written.error().message();
    d->options.manifest = d->dir.file("data/manifest.json");
    d->options.workDir = d->dir.file("work");
    d->options.maxSamples = 800;
    d->options.selectionSamples = 400;
    d->options.selectionGammas = {0.01};
    d->options.selectionCs = {1, 100};
    return d;
  }();
  return *data;
}

void expectInRange(const core::EvaluationSummary& s, const std::string& what) {
  EXPECT_GE(s.curve.aucPr, 0.0) << what;
  EXPECT_LE(s.curve.aucPr, 1.0) << what;
  EXPECT_GE(s.curve.averagePrecision, 0.0) << what;
  EXPECT_LE(s.curve.averagePrecision, 1.0) << what;
  EXPECT_GT(s.points, 0u) << what;
  EXPECT_GT(s.positives, 0u) << what;
  EXPECT_LE(s.positives, s.points) << what;
  EXPECT_EQ(s.curve.points, s.points) << what;
  EXPECT_FALSE(s.curve.recall.empty()) << what;  // the chart has a curve to draw
}

void expectEverySectionInOrder(const core::ExperimentsResult& r,
                               const core::ExperimentsOptions& options,
                               const std::vector<std::string>& messages) {
  EXPECT_EQ(r.datasetName, "tiny");
  EXPECT_EQ(r.clouds, 8u);
  EXPECT_GT(r.seconds, 0.0);

  const auto& ms = r.modelSelection;
  EXPECT_EQ(ms.trainClouds, 2u);   // c0 and c2 are the red training clouds of 50-50
  EXPECT_EQ(ms.folds, 2);          // 3 asked, clamped to the number of clouds
  EXPECT_EQ(ms.cells.size(), 6u);  // linear, rbf and poly, C 1 and 100
  EXPECT_EQ(ms.rows.size(), ms.cells.size() * 2);
  ASSERT_EQ(ms.means.size(), ms.cells.size());
  ASSERT_EQ(ms.perKernel.size(), 3u);
  EXPECT_EQ(ms.perKernel[0].kernel, core::Kernel::Linear);
  EXPECT_EQ(ms.perKernel[1].kernel, core::Kernel::Rbf);
  EXPECT_EQ(ms.perKernel[2].kernel, core::Kernel::Poly);
  for (const auto& k : ms.perKernel) {
    EXPECT_EQ(k.cell.kernel, k.kernel);
    EXPECT_GE(k.meanAucPr, 0.0);
    EXPECT_LE(k.meanAucPr, 1.0);
  }
  EXPECT_FALSE(std::isnan(ms.paperSettingMeanAucPr));  // rbf gamma 0.01, C 100 is in the grid
  EXPECT_LE(ms.paperSettingMeanAucPr, ms.perKernel[1].meanAucPr);
  EXPECT_TRUE(std::filesystem::exists(ms.tuneCsv));

  ASSERT_EQ(r.featuresRed.size(), 4u);
  const char* featureRuns[] = {"hsv linear", "hsv rbf", "hsv,fpfh linear", "hsv,fpfh rbf"};
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(r.featuresRed[i].name, featureRuns[i]);
    EXPECT_EQ(r.featuresRed[i].split, "50-50");
    EXPECT_EQ(r.featuresRed[i].trainClouds, 2u);
    EXPECT_EQ(r.featuresRed[i].testClouds, 2u);  // c1 and c3
    ASSERT_NE(r.featuresRed[i].group("all"), nullptr);
    EXPECT_EQ(r.featuresRed[i].group("green"), nullptr);  // red clouds only
  }

  const char* configs[] = {"paper", "paper+hue2", "paper+fpfh-ms", "paper+context", "best"};
  ASSERT_EQ(r.ablation.size(), 10u);
  std::set<std::string> groups;
  for (std::size_t i = 0; i < r.ablation.size(); ++i) {
    const auto& run = r.ablation[i];
    EXPECT_EQ(run.name, configs[i / 2]);
    EXPECT_EQ(run.split, i % 2 ? "79-21" : "50-50");
    EXPECT_EQ(r.run(run.name, run.split), &run);
    EXPECT_GT(run.supportVectors, 0u);
    EXPECT_GT(run.trainPoints, 0u);
    EXPECT_LE(run.trainPoints, options.maxSamples);
    for (const auto& [g, s] : run.groups)
      groups.insert(g);
  }
  EXPECT_EQ(groups, (std::set<std::string>{"all", "trip1", "trip2", "red", "green", "mixed"}));
  EXPECT_EQ(r.run("paper", "50-50")->config.train.svm.gamma, 0.01);
  EXPECT_TRUE(r.run("best", "50-50")->config.train.standardise);
  EXPECT_EQ(r.run("paper+context", "79-21")->testClouds, 2u);
  EXPECT_EQ(r.run("nothing", "50-50"), nullptr);

  EXPECT_GT(r.speed.points, 0u);
  EXPECT_LE(r.speed.points, core::paperReference().predictPoints);
  EXPECT_EQ(r.speed.supportVectors, r.run("paper", "50-50")->supportVectors);
  EXPECT_GT(r.speed.predictSecondsOneCore, 0.0);
  EXPECT_GT(r.speed.predictSecondsAllCores, 0.0);
  EXPECT_GE(r.speed.threads, 1);

  // Progress went through every section, in order.
  std::vector<std::string> expected = {"Model selection (red peppers)", "Features on red peppers",
                                       "Ablation paper 50-50", "Speed"};
  std::size_t at = 0;
  for (const auto& m : messages)
    if (at < expected.size() && m == expected[at])
      ++at;
  EXPECT_EQ(at, expected.size());
}

void expectSplitCountsOfTheManifest(const core::ExperimentsResult& r) {
  int total = 0;
  for (const auto& n : r.splitCounts) {
    total += n.red + n.green + n.mixed;
    if (n.split == "79-21" && n.trip == 2 && n.subset == "test") {
      EXPECT_EQ(n.red, 1);    // c3
      EXPECT_EQ(n.green, 1);  // c5
      EXPECT_EQ(n.mixed, 0);
    }
  }
  EXPECT_EQ(total, 16);  // every cloud once per split
}

void expectEveryNumberInRange(const core::ExperimentsResult& r) {
  for (const auto& run : r.featuresRed)
    expectInRange(*run.group("all"), run.name);
  for (const auto& run : r.ablation)
    for (const auto& [g, s] : run.groups)
      expectInRange(s, run.name + " " + run.split + " " + g);
}

/// The paper config's groups equal training the same way (trainDetector on prepared clouds)
/// and scoring through evaluateModel, by colour and by trip.
void expectTheSameAsEvaluateModel(const core::ExperimentsResult& r,
                                  const core::ExperimentsOptions& options) {
  const auto dataset = core::loadManifest(options.manifest).value();
  for (const char* split : {"50-50", "79-21"}) {
    const core::ExperimentRun& run = *r.run("paper", split);
    std::vector<core::PreparedCloud> prepared;
    const auto trainClouds = dataset.subset(split, "train").value();
    const auto testClouds = dataset.subset(split, "test").value();
    for (const auto* c : trainClouds)
      prepared.push_back(
          core::prepareCloud(c->resolvedPath, run.config.preprocess, run.config.features).value());
    std::vector<const core::PreparedCloud*> train;
    for (const auto& p : prepared)
      train.push_back(&p);
    core::DetectorConfig config = run.config;
    config.train.maxSamples = options.maxSamples;
    const auto model = core::trainDetector(train, config).value();
    EXPECT_EQ(model.supportVectors(), run.supportVectors) << split;
    for (const char* by : {"colour", "trip"}) {
      std::vector<core::EvaluationInput> test;
      for (const auto* c : testClouds)
        test.push_back({c->resolvedPath, core::evaluationGroup(by, c->id, c->colour, c->trip)});
      const auto ev = core::evaluateModel(model, test, model.preprocess).value();
      ASSERT_NE(run.group("all"), nullptr);
      EXPECT_NEAR(ev.overall.curve.aucPr, run.group("all")->curve.aucPr, 1e-9) << split;
      EXPECT_NEAR(ev.overall.curve.averagePrecision, run.group("all")->curve.averagePrecision, 1e-9)
          << split;
      EXPECT_EQ(ev.overall.points, run.group("all")->points) << split;
      EXPECT_FALSE(ev.groups.empty());
      for (const auto& [g, s] : ev.groups) {
        const auto* mine = run.group(g);
        ASSERT_NE(mine, nullptr) << split << " " << g;
        EXPECT_NEAR(s.curve.aucPr, mine->curve.aucPr, 1e-9) << split << " " << g;
        EXPECT_EQ(s.points, mine->points) << split << " " << g;
        EXPECT_EQ(s.positives, mine->positives) << split << " " << g;
      }
    }
  }
}

TEST(Experiments, RunsEverySectionOnATinyDataset) {
  const auto& data = tinyDataset();
  std::vector<std::string> messages;
  core::Progress progress([&](double, const std::string& m) { messages.push_back(m); });
  const auto r = core::runExperiments(data.options, &progress);
  ASSERT_TRUE(r.ok()) << r.error().message();
  {
    SCOPED_TRACE("structure");
    expectEverySectionInOrder(r.value(), data.options, messages);
  }
  {
    SCOPED_TRACE("split counts");
    expectSplitCountsOfTheManifest(r.value());
  }
  {
    SCOPED_TRACE("ranges");
    expectEveryNumberInRange(r.value());
  }
  {
    SCOPED_TRACE("evaluateModel");
    expectTheSameAsEvaluateModel(r.value(), data.options);
  }
}

TEST(Experiments, CancellingReturnsCancelled) {
  core::ExperimentsOptions options = tinyDataset().options;
  options.workDir += "-cancel";
  core::Progress cancelledAlready;
  cancelledAlready.cancel();
  auto r = core::runExperiments(options, &cancelledAlready);
  ASSERT_FALSE(r.ok());
  EXPECT_TRUE(r.error().isCancelled()) << r.error().message();

  // Cancelled in the middle, once the feature study starts.
  core::Progress parent;
  bool sawAblation = false;
  core::Progress child(
      [&](double, const std::string& m) {
        if (m == "Features on red peppers")
          parent.cancel();
        sawAblation = sawAblation || m.rfind("Ablation", 0) == 0;
      },
      &parent);
  r = core::runExperiments(options, &child);
  ASSERT_FALSE(r.ok());
  EXPECT_TRUE(r.error().isCancelled()) << r.error().message();
  EXPECT_EQ(r.error().kind, core::ErrorKind::Cancelled);
  EXPECT_FALSE(sawAblation);
}

TEST(Experiments, AManifestWithoutThePapersSplitsIsRefused) {
  const auto& data = tinyDataset();
  auto dataset = core::loadManifest(data.options.manifest).value();
  dataset.splits.erase("79-21");
  const std::string manifest = data.dir.file("data/only5050.json");
  ASSERT_TRUE(core::writeManifest(manifest, dataset).ok());
  core::ExperimentsOptions o = data.options;
  o.manifest = manifest;
  const auto r = core::runExperiments(o);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().kind, core::ErrorKind::Invalid);
  EXPECT_EQ(r.error().file, manifest);
  EXPECT_NE(r.error().reason.find("'79-21'"), std::string::npos) << r.error().reason;
}

}  // namespace
