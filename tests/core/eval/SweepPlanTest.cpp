// Guards against a plan whose cells, run one by one, give other rows than a local tune; a
// collect that takes a cell of another plan, a damaged or failed cell, or misses a missing
// one; a resubmit line that names the wrong tasks; and a feature cache that computes a cloud
// twice (or tears a file) when several workers want it at once.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <thread>

#include "TestSupport.h"
#include "ToyPepper.h"
#include "peduncle/core/base/AtomicFile.h"
#include "peduncle/core/eval/SweepPlan.h"
#include "peduncle/core/features/FeatureCache.h"
#include "peduncle/core/io/CloudIO.h"

using namespace peduncle;
using peduncle::test::TempDir;

namespace {

class SweepPlan : public ::testing::Test {
 protected:
  void SetUp() override {
    for (uint32_t s = 1; s <= 4; ++s) {
      const std::string path = dir.file("toy" + std::to_string(s) + ".ply");
      ASSERT_TRUE(core::writeCloud(path, test::toyPepper(s, s == 4)).ok());
      plan.options.train.push_back({"toy" + std::to_string(s), path});
    }
    plan.options.cells =
        core::customGrid({core::Kernel::Rbf, core::Kernel::Linear}, {0.01, 0.1}, {1, 10}, {});
    plan.options.folds = 2;
    plan.options.maxSamples = 1500;
    planDir = dir.file("plan");
  }
  TempDir dir;
  core::TunePlan plan;
  std::string planDir;
};

TEST(SweepPlanText, ArrayRangesAndSlurmTime) {
  EXPECT_EQ(core::arrayRanges({}), "");
  EXPECT_EQ(core::arrayRanges({3}), "3");
  EXPECT_EQ(core::arrayRanges({9, 0, 1, 2, 5, 7, 8, 2}), "0-2,5,7-9");
  EXPECT_EQ(core::slurmTime(1), "00:10:00");  // at least 10 minutes
  EXPECT_EQ(core::slurmTime(3601), "01:01:00");
  EXPECT_EQ(core::slurmTime(2 * 86400 + 3 * 3600), "2-03:00:00");
  core::PlanStatus st;
  st.tasks = 6;
  st.missing = {1, 2, 3};
  st.failed = {5};
  st.failedReasons = {"rbf cell: out of memory"};
  EXPECT_EQ(st.resubmitCommand("/x/tune.sbatch"), "sbatch --array=1-3,5 /x/tune.sbatch");
  EXPECT_EQ(st.describe(), "missing cells 1, 2, 3; failed cell 5 (rbf cell: out of memory)");
  EXPECT_FALSE(st.complete());
}

TEST_F(SweepPlan, WritesPlanAndScriptAndReadsThemBack) {
  plan.slurm.cpusPerTask = 2;
  plan.slurm.extra = {"--partition=long"};
  plan.dataset = "somewhere/manifest.json";
  plan.split = "50-50";
  ASSERT_TRUE(core::writeTunePlan(planDir, plan).ok());
  auto back = core::readTunePlan(planDir);
  ASSERT_TRUE(back.ok()) << back.error().message();
  const auto& o = back.value().options;
  EXPECT_EQ(o.cells, plan.options.cells);
  ASSERT_EQ(o.train.size(), 4u);
  EXPECT_EQ(o.train[2].id, "toy3");
  EXPECT_TRUE(std::filesystem::path(o.train[2].path).is_absolute());
  EXPECT_TRUE(std::filesystem::equivalent(o.train[2].path, plan.options.train[2].path));
  EXPECT_EQ(o.folds, 2);
  EXPECT_EQ(o.maxSamples, 1500u);
  EXPECT_EQ(o.features, plan.options.features);
  EXPECT_EQ(o.preprocess, plan.options.preprocess);
  EXPECT_EQ(o.threads, 2);
  EXPECT_TRUE(std::filesystem::equivalent(o.outDir, planDir));
  EXPECT_EQ(back.value().split, "50-50");
  const std::string script = test::readBytes(planDir + "/tune.sbatch");
  EXPECT_NE(script.find("#SBATCH --array=0-5\n"), std::string::npos) << script;
  EXPECT_NE(script.find("#SBATCH --cpus-per-task=2\n"), std::string::npos);
  EXPECT_NE(script.find("#SBATCH --time="), std::string::npos);
  EXPECT_NE(script.find("#SBATCH --mem="), std::string::npos);
  EXPECT_NE(script.find("#SBATCH --partition=long\n"), std::string::npos);
  EXPECT_NE(script.find("--cell \"$SLURM_ARRAY_TASK_ID\""), std::string::npos);
  EXPECT_TRUE(std::filesystem::is_directory(planDir + "/cells"));

  // Overrides replace the estimates.
  plan.slurm.time = "2-00:00:00";
  plan.slurm.memMb = 12345;
  ASSERT_TRUE(core::writeTunePlan(planDir, plan).ok());
  const std::string again = test::readBytes(planDir + "/tune.sbatch");
  EXPECT_NE(again.find("#SBATCH --time=2-00:00:00\n"), std::string::npos);
  EXPECT_NE(again.find("#SBATCH --mem=12345M\n"), std::string::npos);
}

TEST_F(SweepPlan, RefusesBadPlansAndCells) {
  auto missing = core::readTunePlan(dir.file("nowhere"));
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().kind, core::ErrorKind::Io);
  ASSERT_TRUE(core::writeTunePlan(planDir, plan).ok());
  auto out = core::runTunePlanCell(planDir, 6);
  ASSERT_FALSE(out.ok());
  EXPECT_NE(out.error().reason.find("out of range"), std::string::npos) << out.error().reason;
  ASSERT_TRUE(core::writeFileAtomically(planDir + "/plan.json", "{\"kind\": \"tune\"").ok());
  auto damaged = core::readTunePlan(planDir);
  ASSERT_FALSE(damaged.ok());
  EXPECT_EQ(damaged.error().kind, core::ErrorKind::Format);
  plan.options.train.push_back({"ghost", dir.file("ghost.ply")});
  auto ghost = core::writeTunePlan(planDir, plan);
  ASSERT_FALSE(ghost.ok());
  EXPECT_EQ(ghost.error().file, dir.file("ghost.ply"));
}

TEST_F(SweepPlan, CellsOneByOneEqualALocalRunRowForRow) {
  ASSERT_TRUE(core::writeTunePlan(planDir, plan).ok());
  // Nothing computed yet: every cell missing.
  core::TuneCollection empty;
  auto none = core::collectTunePlan(planDir, &empty);
  ASSERT_FALSE(none.ok());
  EXPECT_EQ(empty.status.missing.size(), 6u);

  std::size_t computed = 0;
  for (std::size_t k = 0; k < plan.options.cells.size(); ++k) {
    auto cell = core::runTunePlanCell(planDir, k);
    ASSERT_TRUE(cell.ok()) << cell.error().message();
    EXPECT_EQ(cell.value().rows.size(), 2u);
    computed += cell.value().featuresComputed;
    EXPECT_TRUE(std::filesystem::exists(planDir + "/cells/" + std::to_string(k) + ".json"));
  }
  EXPECT_EQ(computed, 4u);  // each cloud once, the first cell; the others read the cache
  core::TuneCollection collection;
  auto collected = core::collectTunePlan(planDir, &collection);
  ASSERT_TRUE(collected.ok()) << collected.error().message();
  EXPECT_TRUE(collection.status.complete());

  core::TuneOptions local = plan.options;
  local.outDir = dir.file("local");
  auto ran = core::runTune(local);
  ASSERT_TRUE(ran.ok()) << ran.error().message();
  const auto& a = collected.value().rows;
  const auto& b = ran.value().rows;
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].cell, b[i].cell) << i;
    EXPECT_EQ(a[i].fold, b[i].fold) << i;
    EXPECT_EQ(a[i].aucPr, b[i].aucPr) << i;
    EXPECT_EQ(a[i].averagePrecision, b[i].averagePrecision) << i;
    EXPECT_EQ(a[i].supportVectors, b[i].supportVectors) << i;
    EXPECT_EQ(a[i].fitClouds, b[i].fitClouds) << i;
  }
  EXPECT_EQ(collected.value().best, ran.value().best);
  EXPECT_EQ(collected.value().bestMeanAucPr, ran.value().bestMeanAucPr);
  // tune.csv from the cells, read back, equals the local one but for the fit times.
  const auto csvA = core::readTuneCsv(planDir + "/tune.csv");
  const auto csvB = core::readTuneCsv(local.outDir + "/tune.csv");
  ASSERT_EQ(csvA.size(), csvB.size());
  for (std::size_t i = 0; i < csvA.size(); ++i) {
    EXPECT_EQ(csvA[i].cell, csvB[i].cell);
    EXPECT_EQ(csvA[i].aucPr, csvB[i].aucPr);
    EXPECT_EQ(csvA[i].supportVectors, csvB[i].supportVectors);
  }
  auto modelA = core::Model::load(planDir + "/best.model");
  auto modelB = core::Model::load(local.outDir + "/best.model");
  ASSERT_TRUE(modelA.ok() && modelB.ok());
  EXPECT_EQ(modelA.value().supportVectors(), modelB.value().supportVectors());
  EXPECT_EQ(modelA.value().params.kernel, modelB.value().params.kernel);
  EXPECT_EQ(modelA.value().params.C, modelB.value().params.C);
}

TEST_F(SweepPlan, CollectNamesMissingFailedAndForeignCells) {
  plan.options.cells.resize(4);
  ASSERT_TRUE(core::writeTunePlan(planDir, plan).ok());
  for (std::size_t k = 0; k < 4; ++k)
    ASSERT_TRUE(core::runTunePlanCell(planDir, k).ok());
  // Cell 1 lost, cell 2 damaged, cell 3 computed for another plan of the same folder.
  std::filesystem::remove(planDir + "/cells/1.json");
  ASSERT_TRUE(core::writeFileAtomically(planDir + "/cells/2.json", "{\"version\": 1, ").ok());
  core::TunePlan other = plan;
  other.options.seed = 2;
  ASSERT_TRUE(core::writeTunePlan(planDir, other).ok());
  ASSERT_TRUE(core::writeTunePlan(planDir, plan).ok());  // the same plan again: same fingerprint
  core::TunePlan third = plan;
  third.options.maxSamples = 1400;
  const std::string thirdDir = dir.file("third");
  ASSERT_TRUE(core::writeTunePlan(thirdDir, third).ok());
  ASSERT_TRUE(core::runTunePlanCell(thirdDir, 3).ok());
  std::filesystem::copy_file(thirdDir + "/cells/3.json", planDir + "/cells/3.json",
                             std::filesystem::copy_options::overwrite_existing);

  core::TuneCollection c;
  auto r = core::collectTunePlan(planDir, &c);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().kind, core::ErrorKind::Invalid);
  EXPECT_EQ(c.status.done, std::vector<std::size_t>({0}));
  EXPECT_EQ(c.status.missing, std::vector<std::size_t>({1}));
  EXPECT_EQ(c.status.failed, std::vector<std::size_t>({2, 3}));
  EXPECT_NE(c.status.failedReasons[0].find("damaged"), std::string::npos);
  EXPECT_NE(c.status.failedReasons[1].find("another plan"), std::string::npos);
  EXPECT_NE(r.error().reason.find("missing cell 1"), std::string::npos) << r.error().reason;
  EXPECT_EQ(c.status.resubmitCommand("s.sbatch"), "sbatch --array=1-3 s.sbatch");
  EXPECT_FALSE(std::filesystem::exists(planDir + "/tune.csv"));
  // Rerunning just those completes it.
  for (std::size_t k : {1, 2, 3})
    ASSERT_TRUE(core::runTunePlanCell(planDir, k).ok());
  EXPECT_TRUE(core::collectTunePlan(planDir).ok());
  EXPECT_EQ(core::readTuneCsv(planDir + "/tune.csv").size(), 8u);
}

TEST_F(SweepPlan, FailedCellIsWrittenAndNamed) {
  ASSERT_TRUE(core::writeTunePlan(planDir, plan).ok());
  // The cloud vanished after planning: every cell fails and says so in its file.
  std::filesystem::remove(plan.options.train[1].path);
  auto r = core::runTunePlanCell(planDir, 0);
  ASSERT_FALSE(r.ok());
  core::TuneCollection c;
  ASSERT_FALSE(core::collectTunePlan(planDir, &c).ok());
  ASSERT_EQ(c.status.failed, std::vector<std::size_t>({0}));
  EXPECT_NE(c.status.failedReasons[0].find("toy2.ply"), std::string::npos)
      << c.status.failedReasons[0];
  EXPECT_EQ(c.status.missing.size(), 5u);
}

TEST_F(SweepPlan, ConcurrentWorkersComputeEachCloudOnce) {
  const std::string cache = dir.file("cache");
  ASSERT_TRUE(core::createFeatureCacheDir(cache).ok());
  constexpr int kWorkers = 4;
  std::atomic<int> computed{0}, failures{0};
  std::vector<core::CloudFeatures> got(kWorkers);
  std::vector<std::thread> pool;
  for (int w = 0; w < kWorkers; ++w)
    pool.emplace_back([&, w] {
      bool c = false;
      auto f = core::cachedFeatures(plan.options.train[0].path, plan.options.features,
                                    plan.options.preprocess, cache, &c);
      if (!f.ok()) {
        ++failures;
        return;
      }
      computed += c ? 1 : 0;
      got[static_cast<std::size_t>(w)] = std::move(f).value();
    });
  for (auto& t : pool)
    t.join();
  EXPECT_EQ(failures.load(), 0);
  EXPECT_EQ(computed.load(), 1);
  for (int w = 1; w < kWorkers; ++w) {
    EXPECT_EQ(got[static_cast<std::size_t>(w)].labels, got[0].labels);
    EXPECT_TRUE(got[static_cast<std::size_t>(w)].features.values == got[0].features.values);
  }
  // One whole file and nothing else: no lock or temporary file left behind.
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(cache))
    names.push_back(e.path().filename().string());
  ASSERT_EQ(names.size(), 1u) << names[0];
  EXPECT_NE(names[0].find(".features"), std::string::npos);
}

}  // namespace
