// A tiny reproduce run: a few clouds with both of the paper's split names, two settings in the
// model-selection sweep; the report has every section and the JSON every number.

#include <gtest/gtest.h>

#include <filesystem>

#include <nlohmann/json.hpp>

#include <set>
#include "CliRunner.h"
#include "TestSupport.h"
#include "TinyPaperDataset.h"

#include "peduncle/core/synth/SynthDataset.h"

using namespace peduncle;
using peduncle::test::TempDir;

namespace {

TEST(ReproduceCli, TinyRunWritesEverySection) {
  TempDir dir;
  const auto spec = test::tinyPaperDataset(500, core::Clutter::Low);
  ASSERT_TRUE(core::writeSynthDataset(spec, dir.file("data")).ok());
  auto r = test::runCli(
      "reproduce --json --dataset " + test::quote(dir.file("data/manifest.json")) + " --report " +
      test::quote(dir.file("report")) +
      " --max-samples 1500 --selection-samples 800 --selection-gammas 0.01 --selection-Cs 1,100");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"model_selection", "features_red", "speed", "ablation", "cut_poses"})
    EXPECT_TRUE(j.contains(key)) << key;
  // Section 7: both 50-50 models' cuts on the test clouds' truth files, counted consistently.
  for (const char* config : {"paper", "best"}) {
    const auto& c = j["cut_poses"][config];
    EXPECT_GT(c["clouds"].get<int>(), 0) << config;
    EXPECT_LE(c["succeeded"].get<int>(), c["counted"].get<int>()) << config;
    EXPECT_NEAR(
        c["success_rate"].get<double>(),
        c["counted"].get<int>() ? c["succeeded"].get<double>() / c["counted"].get<double>() : 0.0,
        1e-12);
    EXPECT_TRUE(
        std::filesystem::exists(dir.file(std::string("report/models/") + config + "-50-50.model")));
  }
  EXPECT_EQ(j["features_red"].size(), 4u);
  std::set<std::string> configs, groups;
  for (const auto& a : j["ablation"]) {
    configs.insert(a["config"].get<std::string>());
    groups.insert(a["group"].get<std::string>());
    EXPECT_TRUE(a.contains("auc_pr") && a.contains("average_precision") && a.contains("split"));
  }
  EXPECT_EQ(configs, (std::set<std::string>{"paper", "paper+hue2", "paper+fpfh-ms", "paper+context",
                                            "best"}));
  for (const char* g : {"all", "trip1", "trip2", "red", "green", "mixed"})
    EXPECT_TRUE(groups.count(g)) << g;
  const std::string md = test::readBytes(dir.file("report/report.md"));
  for (const char* section :
       {"## 1. Model selection", "## 2. Features on red", "## 3. The 50-50 and 79-21",
        "## 4. Per colour", "## 5. Speed", "## 6. Ablation", "## 7. Cut poses", "0.971", "0.52"})
    EXPECT_NE(md.find(section), std::string::npos) << section;
  for (const char* fig : {"fig_features_red.png", "fig_split_50-50.png", "fig_split_79-21.png",
                          "fig_colour.png", "model_selection/heatmap.png"})
    EXPECT_EQ(test::readBytes(dir.file(std::string("report/") + fig)).substr(1, 3), "PNG") << fig;
}

TEST(ReproduceCli, ASplitWithoutRedTestCloudsIsRefusedWithTheReason) {
  TempDir dir;
  core::SynthDatasetSpec spec;
  spec.name = "no-red-test";
  for (int i = 0; i < 4; ++i) {
    core::SynthCloudSpec c;
    c.id = "c" + std::to_string(i);
    c.params.seed = 600 + static_cast<uint64_t>(i);
    c.params.colour = i < 2 ? core::PepperColour::Red : core::PepperColour::Green;
    c.params.redFraction = i < 2 ? 1 : 0;
    spec.clouds.push_back(c);
  }
  spec.splits["50-50"] = {{"c0", "c1", "c2"}, {"c3"}};
  spec.splits["79-21"] = {{"c0", "c1", "c2"}, {"c3"}};
  ASSERT_TRUE(core::writeSynthDataset(spec, dir.file("data")).ok());
  auto r = test::runCli("reproduce --dataset " + test::quote(dir.file("data/manifest.json")) +
                        " --report " + test::quote(dir.file("report")));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("needs at least 2 red training clouds and 1 red test cloud"),
            std::string::npos)
      << r.err;
}

/// `reproduce --json` without what differs between two runs: timings and where files went.
nlohmann::json withoutTimesAndPaths(const nlohmann::json& j) {
  if (j.is_object()) {
    nlohmann::json out = nlohmann::json::object();
    for (const auto& [key, value] : j.items())
      if (key.find("seconds") == std::string::npos && key != "report" && key != "tune_csv")
        out[key] = withoutTimesAndPaths(value);
    return out;
  }
  if (j.is_array()) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& v : j)
      out.push_back(withoutTimesAndPaths(v));
    return out;
  }
  return j;
}

TEST(ReproduceCli, PlanTasksAsArrayTasksGiveTheLocalReport) {
  TempDir dir;
  const auto spec = test::tinyPaperDataset(520, core::Clutter::Low);
  ASSERT_TRUE(core::writeSynthDataset(spec, dir.file("data")).ok());
  const std::string settings =
      " --dataset " + test::quote(dir.file("data/manifest.json")) +
      " --max-samples 1000 --selection-samples 500 --selection-gammas 0.01 --selection-Cs 1,100";
  auto local =
      test::runCli("reproduce --json --report " + test::quote(dir.file("local")) + settings);
  ASSERT_EQ(local.code, 0) << local.err;
  const std::string plan = dir.file("plan");
  auto planned = test::runCli("reproduce --json --plan " + test::quote(plan) + settings);
  ASSERT_EQ(planned.code, 0) << planned.err;
  EXPECT_EQ(nlohmann::json::parse(planned.out)["tasks"], 15);
  const std::string script = plan + "/reproduce.sbatch";
  EXPECT_NE(test::readBytes(script).find("#SBATCH --array=0-14\n"), std::string::npos);

  // Tasks 1-14 as an array job would run them: the script itself, SLURM_ARRAY_TASK_ID picking
  // the model, two at a time; the model selection (task 0) held back.
  std::string all = "for k in $(seq 1 14); do echo $k; done | xargs -P 2 -I {} sh -c " +
                    test::quote("SLURM_ARRAY_TASK_ID={} PEDUNCLE=" + test::quote(PEDUNCLE_CLI) +
                                " bash " + test::quote(script) + " >/dev/null 2>&1");
  ASSERT_EQ(std::system(all.c_str()), 0);
  auto partial = test::runCli("reproduce --collect " + test::quote(plan) + " --resubmit");
  EXPECT_EQ(partial.code, 2);
  EXPECT_NE(partial.err.find("missing model 0"), std::string::npos) << partial.err;
  EXPECT_NE(partial.out.find("sbatch --array=0 "), std::string::npos) << partial.out;
  EXPECT_FALSE(std::filesystem::exists(plan + "/report.md"));
  ASSERT_EQ(test::runCli("reproduce --plan " + test::quote(plan) + " --cell 0").code, 0);
  auto collected = test::runCli("reproduce --json --collect " + test::quote(plan));
  ASSERT_EQ(collected.code, 0) << collected.err;

  // Every number of the report but the timings, and the same report sections and figures.
  const auto a = withoutTimesAndPaths(nlohmann::json::parse(collected.out));
  const auto b = withoutTimesAndPaths(nlohmann::json::parse(local.out));
  for (const char* key : {"model_selection", "features_red", "ablation", "cut_poses"})
    EXPECT_EQ(a[key], b[key]) << key;
  EXPECT_EQ(a, b);
  for (const char* file :
       {"report.md", "fig_features_red.png", "fig_split_50-50.png", "fig_colour.png",
        "model_selection/heatmap.png", "models/paper-50-50.model", "models/best-50-50.model"})
    EXPECT_TRUE(std::filesystem::exists(plan + "/" + file)) << file;
}

}  // namespace
