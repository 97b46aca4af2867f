// Guards against `reproduce` as a plan giving another result than a local run: its tasks, run
// one by one as separate array tasks would, and collected, must rebuild the same model
// selection, the same evaluation summaries (curves point for point) and the same models; a
// collect must name a missing or damaged task and refuse to assemble.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "TestSupport.h"
#include "TinyPaperDataset.h"
#include "peduncle/core/base/AtomicFile.h"
#include "peduncle/core/eval/ReproducePlan.h"
#include "peduncle/core/synth/SynthDataset.h"

using namespace peduncle;
using peduncle::test::TempDir;

namespace {

void expectSameRun(const core::ExperimentRun& a, const core::ExperimentRun& b) {
  SCOPED_TRACE(a.name + " " + a.split);
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.split, b.split);
  EXPECT_EQ(a.config.features.toJson(), b.config.features.toJson());
  EXPECT_EQ(a.config.train.svm.kernel, b.config.train.svm.kernel);
  EXPECT_EQ(a.trainClouds, b.trainClouds);
  EXPECT_EQ(a.testClouds, b.testClouds);
  EXPECT_EQ(a.trainPoints, b.trainPoints);
  EXPECT_EQ(a.supportVectors, b.supportVectors);
  ASSERT_EQ(a.groups.size(), b.groups.size());
  for (const auto& [name, g] : a.groups) {
    ASSERT_TRUE(b.groups.count(name)) << name;
    const auto& h = b.groups.at(name);
    EXPECT_EQ(g.points, h.points) << name;
    EXPECT_EQ(g.positives, h.positives) << name;
    EXPECT_EQ(g.curve.aucPr, h.curve.aucPr) << name;
    EXPECT_EQ(g.curve.averagePrecision, h.curve.averagePrecision) << name;
    EXPECT_EQ(g.curve.bestF1, h.curve.bestF1) << name;
    EXPECT_EQ(g.curve.thresholdAtBestF1, h.curve.thresholdAtBestF1) << name;
    EXPECT_EQ(g.curve.thresholds, h.curve.thresholds) << name;
    EXPECT_EQ(g.curve.precision, h.curve.precision) << name;
    EXPECT_EQ(g.curve.recall, h.curve.recall) << name;
  }
}

TEST(ReproducePlan, TasksOneByOneEqualALocalRun) {
  TempDir dir;
  const auto spec = test::tinyPaperDataset(900, core::Clutter::None);
  ASSERT_TRUE(core::writeSynthDataset(spec, dir.file("data")).ok());
  core::ReproducePlan plan;
  auto& o = plan.options;
  o.manifest = dir.file("data/manifest.json");
  o.maxSamples = 800;
  o.selectionSamples = 400;
  o.selectionGammas = {0.01};
  o.selectionCs = {1, 100};
  const std::string planDir = dir.file("plan");
  ASSERT_TRUE(core::writeReproducePlan(planDir, plan).ok());
  const std::string script = test::readBytes(planDir + "/reproduce.sbatch");
  const std::size_t tasks = core::experimentTasks().size();
  EXPECT_EQ(tasks, 15u);  // the sweep, 4 feature-study models, 5 configurations x 2 splits
  EXPECT_NE(script.find("#SBATCH --array=0-14\n"), std::string::npos) << script;
  EXPECT_NE(script.find(" reproduce --plan "), std::string::npos) << script;
  auto read = core::readReproducePlan(planDir);
  ASSERT_TRUE(read.ok()) << read.error().message();
  EXPECT_EQ(read.value().options.workDir, planDir);  // the report goes into the plan folder

  // Last task first, as an array's tasks may run in any order; one task held back.
  for (std::size_t k = tasks; k-- > 1;) {
    auto r = core::runReproducePlanTask(planDir, k);
    ASSERT_TRUE(r.ok()) << k << ": " << r.error().message();
  }
  core::ReproduceCollection partial;
  auto incomplete = core::collectReproducePlan(planDir, &partial);
  ASSERT_FALSE(incomplete.ok());
  EXPECT_EQ(partial.status.missing, std::vector<std::size_t>({0}));
  EXPECT_NE(incomplete.error().reason.find("missing model 0"), std::string::npos)
      << incomplete.error().reason;
  ASSERT_TRUE(core::runReproducePlanTask(planDir, 0).ok());
  // A damaged task is named as failed, and its rerun completes the plan.
  const std::string cell3 = planDir + "/cells/3.json";
  const std::string good = test::readBytes(cell3);
  ASSERT_TRUE(core::writeFileAtomically(cell3, good.substr(0, good.size() / 2)).ok());
  auto damaged = core::collectReproducePlan(planDir, &partial);
  ASSERT_FALSE(damaged.ok());
  EXPECT_EQ(partial.status.failed, std::vector<std::size_t>({3}));
  EXPECT_EQ(partial.status.resubmitCommand("r.sbatch"), "sbatch --array=3 r.sbatch");
  ASSERT_TRUE(core::writeFileAtomically(cell3, good).ok());
  auto collected = core::collectReproducePlan(planDir);
  ASSERT_TRUE(collected.ok()) << collected.error().message();

  core::ExperimentsOptions local = o;
  local.workDir = dir.file("local");
  auto ran = core::runExperiments(local);
  ASSERT_TRUE(ran.ok()) << ran.error().message();
  const auto& a = collected.value();
  const auto& b = ran.value();
  EXPECT_EQ(a.datasetName, b.datasetName);
  EXPECT_EQ(a.clouds, b.clouds);
  EXPECT_EQ(a.splitCounts.size(), b.splitCounts.size());
  EXPECT_GT(a.seconds, 0.0);

  const auto& ma = a.modelSelection;
  const auto& mb = b.modelSelection;
  EXPECT_EQ(ma.trainClouds, mb.trainClouds);
  EXPECT_EQ(ma.folds, mb.folds);
  EXPECT_EQ(ma.cells, mb.cells);
  ASSERT_EQ(ma.rows.size(), mb.rows.size());
  for (std::size_t i = 0; i < ma.rows.size(); ++i) {
    EXPECT_EQ(ma.rows[i].cell, mb.rows[i].cell) << i;
    EXPECT_EQ(ma.rows[i].fold, mb.rows[i].fold) << i;
    EXPECT_EQ(ma.rows[i].aucPr, mb.rows[i].aucPr) << i;
    EXPECT_EQ(ma.rows[i].supportVectors, mb.rows[i].supportVectors) << i;
  }
  EXPECT_EQ(ma.means, mb.means);
  EXPECT_EQ(ma.best, mb.best);
  ASSERT_EQ(ma.perKernel.size(), mb.perKernel.size());
  for (std::size_t i = 0; i < ma.perKernel.size(); ++i)
    EXPECT_EQ(ma.perKernel[i].cell, mb.perKernel[i].cell) << i;
  EXPECT_EQ(ma.paperSettingMeanAucPr, mb.paperSettingMeanAucPr);
  EXPECT_TRUE(std::filesystem::exists(ma.tuneCsv));

  ASSERT_EQ(a.featuresRed.size(), b.featuresRed.size());
  for (std::size_t i = 0; i < a.featuresRed.size(); ++i)
    expectSameRun(a.featuresRed[i], b.featuresRed[i]);
  ASSERT_EQ(a.ablation.size(), b.ablation.size());
  for (std::size_t i = 0; i < a.ablation.size(); ++i)
    expectSameRun(a.ablation[i], b.ablation[i]);

  EXPECT_EQ(a.speed.points, b.speed.points);
  EXPECT_EQ(a.speed.supportVectors, b.speed.supportVectors);
  EXPECT_EQ(a.speed.trainPoints, b.speed.trainPoints);
  ASSERT_EQ(a.models.size(), 2u);
  for (const char* name : {"paper", "best"}) {
    auto ma2 = core::Model::load(a.models.at(name));
    auto mb2 = core::Model::load(b.models.at(name));
    ASSERT_TRUE(ma2.ok() && mb2.ok()) << name;
    EXPECT_EQ(ma2.value().supportVectors(), mb2.value().supportVectors()) << name;
  }
}

TEST(ReproducePlan, RefusesADatasetALocalRunRefuses) {
  TempDir dir;
  const auto spec = test::tinyPaperDataset(950, core::Clutter::None);
  ASSERT_TRUE(core::writeSynthDataset(spec, dir.file("data")).ok());
  // The same clouds without the 79-21 split: refused before anything is written.
  auto manifest = nlohmann::json::parse(test::readBytes(dir.file("data/manifest.json")));
  manifest["splits"].erase("79-21");
  ASSERT_TRUE(core::writeFileAtomically(dir.file("data/no-79-21.json"), manifest.dump()).ok());
  core::ReproducePlan plan;
  plan.options.manifest = dir.file("data/no-79-21.json");
  const auto st = core::writeReproducePlan(dir.file("plan"), plan);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.error().reason.find("79-21"), std::string::npos) << st.error().reason;
  EXPECT_FALSE(std::filesystem::exists(dir.file("plan/plan.json")));
  // A task index past the plan is refused and names plan.json.
  plan.options.manifest = dir.file("data/manifest.json");
  ASSERT_TRUE(core::writeReproducePlan(dir.file("plan2"), plan).ok());
  auto past = core::runReproducePlanTask(dir.file("plan2"), 15);
  ASSERT_FALSE(past.ok());
  EXPECT_NE(past.error().reason.find("out of range"), std::string::npos) << past.error().reason;
  EXPECT_NE(past.error().file.find("plan.json"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(dir.file("plan2/cells/15.json")));
}

}  // namespace
