// Guards against `--plan` / `--cell` / `--collect` giving other results than the local
// commands: a tune whose cells, run as separate processes at once, give another tune.csv or
// compute a cloud's features more than once; a collect that does not name a missing cell or
// prints the wrong resubmit line; batch scoring whose summary disagrees with `evaluate`.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "CliRunner.h"
#include "TestSupport.h"

using namespace peduncle;
using peduncle::test::TempDir;

namespace {

const std::string kManifest = std::string(PEDUNCLE_SOURCE_DIR) + "/datasets/sample/manifest.json";
const std::string kGrid = " --dataset " + test::quote(kManifest) +
                          " --split 50-50 --kernels rbf,linear --gammas 0.01,0.1 --Cs 1,10 "
                          "--folds 3 --max-samples 1500";

/// tune.csv without its fit_seconds column (the 8th of 10): what must match row for row.
std::vector<std::string> rowsWithoutTimes(const std::string& csv) {
  std::vector<std::string> rows;
  std::istringstream in(test::readBytes(csv));
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string x;
    while (std::getline(ss, x, ','))
      f.push_back(x);
    if (f.size() == 10)
      f.erase(f.begin() + 7);
    std::string joined;
    for (const auto& v : f)
      joined += v + ",";
    rows.push_back(joined);
  }
  return rows;
}

TEST(PlanCli, TuneCellsAsConcurrentProcessesEqualTheLocalRun) {
  TempDir dir;
  const std::string plan = dir.file("plan");
  auto local = test::runCli("tune --json --out " + test::quote(dir.file("local")) + kGrid);
  ASSERT_EQ(local.code, 0) << local.err;
  auto planned = test::runCli("tune --json --plan " + test::quote(plan) + kGrid);
  ASSERT_EQ(planned.code, 0) << planned.err;
  const auto pj = nlohmann::json::parse(planned.out);
  EXPECT_EQ(pj["cells"], 6);
  const std::string script = test::readBytes(plan + "/tune.sbatch");
  EXPECT_NE(script.find("#SBATCH --array=0-5\n"), std::string::npos) << script;

  // Cells 0-2 at once, as three processes on an empty cache; then the rest.
  std::string all;
  for (int k = 0; k < 3; ++k)
    all += test::quote(PEDUNCLE_CLI) + " tune --json --plan " + test::quote(plan) + " --cell " +
           std::to_string(k) + " >" + test::quote(dir.file("cell" + std::to_string(k))) +
           " 2>&1 & ";
  all += "wait";
  ASSERT_EQ(std::system(all.c_str()), 0);
  std::size_t computed = 0;
  for (int k = 0; k < 3; ++k) {
    const std::string out = test::readBytes(dir.file("cell" + std::to_string(k)));
    ASSERT_NO_THROW(computed += nlohmann::json::parse(out)["features_computed"].get<std::size_t>())
        << out;
  }
  EXPECT_EQ(computed, 3u);  // three training clouds, each computed by one process only
  for (const auto& e : std::filesystem::directory_iterator(plan + "/cache"))
    EXPECT_EQ(e.path().extension(), ".features") << e.path();

  // Cells 3 and 5 done, 4 missing: collect names it and prints the line for it alone.
  for (int k : {3, 5})
    ASSERT_EQ(
        test::runCli("tune --plan " + test::quote(plan) + " --cell " + std::to_string(k)).code, 0);
  auto partial = test::runCli("tune --collect " + test::quote(plan) + " --resubmit");
  EXPECT_EQ(partial.code, 2);
  EXPECT_NE(partial.err.find("missing cell 4"), std::string::npos) << partial.err;
  const std::string abs = std::filesystem::absolute(plan).lexically_normal().string();
  EXPECT_EQ(partial.out, "sbatch --array=4 " + abs + "/tune.sbatch\n");
  EXPECT_FALSE(std::filesystem::exists(plan + "/tune.csv"));

  // The task as the script runs it: SLURM_ARRAY_TASK_ID picks the cell.
  const std::string viaScript = "SLURM_ARRAY_TASK_ID=4 PEDUNCLE=" + test::quote(PEDUNCLE_CLI) +
                                " bash " + test::quote(plan + "/tune.sbatch") + " >/dev/null";
  ASSERT_EQ(std::system(viaScript.c_str()), 0);
  auto collected = test::runCli("tune --json --collect " + test::quote(plan));
  ASSERT_EQ(collected.code, 0) << collected.err;
  const auto a = nlohmann::json::parse(local.out), b = nlohmann::json::parse(collected.out);
  for (const char* key : {"kernel", "gamma", "C", "mean_auc_pr", "mean_average_precision", "rows"})
    EXPECT_EQ(a[key], b[key]) << key;
  const auto rowsA = rowsWithoutTimes(dir.file("local/tune.csv"));
  const auto rowsB = rowsWithoutTimes(plan + "/tune.csv");
  ASSERT_EQ(rowsA.size(), 19u);
  EXPECT_EQ(rowsA, rowsB);
  EXPECT_EQ(test::readBytes(plan + "/heatmap.png").substr(1, 3), "PNG");
  EXPECT_TRUE(std::filesystem::exists(plan + "/best.model"));
}

TEST(PlanCli, TuneModeFlagsAreChecked) {
  TempDir dir;
  EXPECT_EQ(test::runCli("tune --cell 0" + kGrid).code, 1);
  EXPECT_EQ(test::runCli("tune --resubmit --out " + test::quote(dir.file("t")) + kGrid).code, 1);
  EXPECT_EQ(test::runCli("tune" + kGrid).code, 1);  // neither --out nor --plan
  auto noPlan = test::runCli("tune --collect " + test::quote(dir.file("nothing")));
  EXPECT_EQ(noPlan.code, 2);
  EXPECT_NE(noPlan.err.find("plan.json"), std::string::npos) << noPlan.err;
  ASSERT_EQ(test::runCli("tune --plan " + test::quote(dir.file("p")) + kGrid).code, 0);
  auto outOfRange = test::runCli("tune --plan " + test::quote(dir.file("p")) + " --cell 6");
  EXPECT_EQ(outOfRange.code, 2);
  EXPECT_NE(outOfRange.err.find("out of range"), std::string::npos) << outOfRange.err;
}

TEST(PlanCli, BatchScoringPlanMatchesEvaluate) {
  TempDir dir;
  const std::string model = dir.file("m.model");
  ASSERT_EQ(test::runCli("train --dataset " + test::quote(kManifest) +
                         " --split 50-50 --max-samples 1500 --out " + test::quote(model))
                .code,
            0);
  const std::string plan = dir.file("plan");
  auto planned = test::runCli("predict --json --model " + test::quote(model) + " --dataset " +
                              test::quote(kManifest) + " --split 50-50 --subset test --out " +
                              test::quote(dir.file("scored")) + " --plan " + test::quote(plan));
  ASSERT_EQ(planned.code, 0) << planned.err;
  EXPECT_EQ(nlohmann::json::parse(planned.out)["clouds"], 3);
  EXPECT_NE(test::readBytes(plan + "/predict.sbatch").find("#SBATCH --array=0-2\n"),
            std::string::npos);
  for (int k : {0, 2})
    ASSERT_EQ(
        test::runCli("predict --plan " + test::quote(plan) + " --cell " + std::to_string(k)).code,
        0);
  auto partial = test::runCli("predict --collect " + test::quote(plan) + " --resubmit");
  EXPECT_EQ(partial.code, 2);
  EXPECT_NE(partial.err.find("missing cloud 1"), std::string::npos) << partial.err;
  EXPECT_NE(partial.out.find("sbatch --array=1 "), std::string::npos) << partial.out;
  ASSERT_EQ(test::runCli("predict --plan " + test::quote(plan) + " --cell 1").code, 0);
  auto collected = test::runCli("predict --json --collect " + test::quote(plan));
  ASSERT_EQ(collected.code, 0) << collected.err;
  const auto c = nlohmann::json::parse(collected.out);

  auto evaluated = test::runCli("evaluate --json --dataset " + test::quote(kManifest) +
                                " --split 50-50 --subset test --model " + test::quote(model));
  ASSERT_EQ(evaluated.code, 0) << evaluated.err;
  const auto e = nlohmann::json::parse(evaluated.out);
  EXPECT_EQ(c["labelled"], e["points"]);
  EXPECT_EQ(c["positives"], e["positives"]);
  EXPECT_NEAR(c["auc_pr"].get<double>(), e["auc_pr"].get<double>(), 1e-9);
  const auto summary = nlohmann::json::parse(test::readBytes(dir.file("scored/summary.json")));
  ASSERT_EQ(summary["per_cloud"].size(), 3u);
  for (const auto& cloud : summary["per_cloud"])
    EXPECT_TRUE(std::filesystem::exists(cloud["scored"].get<std::string>())) << cloud["scored"];

  // Without --plan: the same files, here, cloud after cloud.
  auto here = test::runCli("predict --json --model " + test::quote(model) + " --dataset " +
                           test::quote(kManifest) + " --split 50-50 --out " +
                           test::quote(dir.file("here")));
  ASSERT_EQ(here.code, 0) << here.err;
  EXPECT_NEAR(nlohmann::json::parse(here.out)["auc_pr"].get<double>(), e["auc_pr"].get<double>(),
              1e-9);
}

}  // namespace
