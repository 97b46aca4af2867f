// generate, stats and the --dataset forms of train and evaluate, end to end. Guards against a
// generated dataset or manifest that differs from core's and splits read wrongly by the CLI.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "CliRunner.h"
#include "TestSupport.h"
#include "peduncle/core/detector/Model.h"
#include "peduncle/core/eval/Tune.h"
#include "peduncle/core/io/Dataset.h"

using namespace peduncle;
using peduncle::test::TempDir;

namespace {

TEST(DatasetCli, GenerateIsByteIdenticalAcrossRuns) {
  TempDir a, b;
  for (const auto* dir : {&a, &b}) {
    auto r = test::runCli("generate --json --out " + test::quote(dir->path().string()) +
                          " --count 3 --seed 5 --colour mixed --clutter high --trip 2");
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(nlohmann::json::parse(r.out)["clouds"], 3);
  }
  for (const char* f : {"cloud_001.ply", "cloud_002.ply", "cloud_003.ply", "manifest.json"})
    EXPECT_TRUE(test::readBytes(a.file(f)) == test::readBytes(b.file(f))) << f;
  auto d = core::loadManifest(a.file("manifest.json"));
  ASSERT_TRUE(d.ok()) << d.error().message();
  for (const auto& c : d.value().clouds) {
    EXPECT_EQ(c.colour, "mixed");
    EXPECT_EQ(c.trip, 2);
  }
}

TEST(DatasetCli, TrainAndEvaluateOnTheSampleSplit) {
  TempDir dir;
  const std::string manifest = std::string(PEDUNCLE_SOURCE_DIR) + "/datasets/sample/manifest.json";
  const std::string model = dir.file("m.model");
  auto train = test::runCli("train --json --dataset " + test::quote(manifest) +
                            " --split 50-50 --max-samples 3000 --out " + test::quote(model));
  ASSERT_EQ(train.code, 0) << train.err;
  EXPECT_EQ(nlohmann::json::parse(train.out)["train_points"], 3000);
  auto m = core::Model::load(model);
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(m.value().training.clouds.size(), 3u);  // the train half, by id
  auto eval = test::runCli("evaluate --json --by colour --dataset " + test::quote(manifest) +
                           " --split 50-50 --model " + test::quote(model));
  ASSERT_EQ(eval.code, 0) << eval.err;
  const auto j = nlohmann::json::parse(eval.out);
  for (const char* g : {"red", "green", "mixed"})
    EXPECT_TRUE(j["groups"].contains(g)) << g;
  std::size_t groupPoints = 0;
  for (const auto& [k, v] : j["groups"].items())
    groupPoints += v["points"].get<std::size_t>();
  EXPECT_EQ(groupPoints, j["points"].get<std::size_t>());

  auto byTrip = test::runCli("evaluate --json --by trip --dataset " + test::quote(manifest) +
                             " --split 50-50 --subset train --model " + test::quote(model));
  ASSERT_EQ(byTrip.code, 0) << byTrip.err;
  EXPECT_TRUE(nlohmann::json::parse(byTrip.out)["groups"].contains("trip1"));

  auto badSplit = test::runCli("evaluate --dataset " + test::quote(manifest) +
                               " --split 79-21 --model " + test::quote(model));
  EXPECT_EQ(badSplit.code, 2);
  EXPECT_NE(badSplit.err.find("unknown split '79-21'"), std::string::npos) << badSplit.err;
  EXPECT_EQ(test::runCli("evaluate --by colour --model " + test::quote(model) + " x.ply").code, 1);
}

TEST(DatasetCli, TuneWritesTableHeatmapAndBestModelAndResumes) {
  TempDir dir;
  const std::string manifest = std::string(PEDUNCLE_SOURCE_DIR) + "/datasets/sample/manifest.json";
  const std::string args = "tune --json --out " + test::quote(dir.path().string()) + " --dataset " +
                           test::quote(manifest) +
                           " --split 50-50 --kernels rbf,linear --gammas 0.01,0.1 "
                           "--Cs 1,10 --folds 3 --max-samples 2000 --standardise";
  auto r = test::runCli(args);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key :
       {"kernel", "gamma", "C", "mean_auc_pr", "mean_average_precision", "best_model"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["cells"], 6);
  EXPECT_EQ(j["rows"], 18);
  EXPECT_EQ(test::readBytes(dir.file("heatmap.png")).substr(1, 3), "PNG");
  EXPECT_TRUE(core::Model::load(dir.file("best.model")).ok());
  auto again = test::runCli(args);
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_EQ(nlohmann::json::parse(again.out)["resumed_rows"], 18);
}

TEST(DatasetCli, TuneScreenRefitsTheBestCellsAndSaysWhich) {
  TempDir dir;
  const std::string manifest = std::string(PEDUNCLE_SOURCE_DIR) + "/datasets/sample/manifest.json";
  const std::string grid = " --dataset " + test::quote(manifest) +
                           " --split 50-50 --kernels rbf --gammas 0.001,0.01,0.1 --Cs 1,10,100 "
                           "--folds 3 --max-samples 1500";
  auto r = test::runCli("tune --json --out " + test::quote(dir.path().string()) + grid +
                        " --screen 300");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j.contains("screening")) << r.out;
  EXPECT_EQ(j["screening"]["samples"], 300);
  const auto& refitted = j["screening"]["refitted"];
  ASSERT_EQ(refitted.size(), 3u);  // max(3, 9 cells / 8)
  bool bestRefitted = false;
  for (const auto& c : refitted)
    bestRefitted = bestRefitted || (c["gamma"] == j["gamma"] && c["C"] == j["C"]);
  EXPECT_TRUE(bestRefitted) << r.out;
  std::size_t full = 0, screening = 0;
  for (const auto& row : core::readTuneCsv(dir.file("tune.csv"))) {
    full += row.maxSamples == 1500;
    screening += row.maxSamples == 300;
  }
  EXPECT_EQ(full, 3u * 3u);
  EXPECT_EQ(screening, 6u * 3u);
  // A screening sample no smaller than the full one is refused, naming the flag.
  auto bad = test::runCli("tune --out " + test::quote(dir.file("bad")) + grid + " --screen 1500");
  EXPECT_EQ(bad.code, 1) << bad.err;
  EXPECT_NE(bad.err.find("--screen"), std::string::npos) << bad.err;
}

TEST(DatasetCli, ConfigBestAndExplicitFlagsOverrideIt) {
  TempDir dir;
  const std::string manifest = std::string(PEDUNCLE_SOURCE_DIR) + "/datasets/sample/manifest.json";
  const std::string base = "train --json --dataset " + test::quote(manifest) +
                           " --split 50-50 --max-samples 2000 --config best --out ";
  auto best = test::runCli(base + test::quote(dir.file("best.model")));
  ASSERT_EQ(best.code, 0) << best.err;
  EXPECT_EQ(nlohmann::json::parse(best.out)["features"], "hue2,fpfh-ms,context");
  auto m = core::Model::load(dir.file("best.model")).value();
  EXPECT_TRUE(m.scaling.enabled());
  EXPECT_DOUBLE_EQ(m.params.gamma, 0.002);
  EXPECT_DOUBLE_EQ(m.params.C, 10.0);
  EXPECT_EQ(m.dimension(), 4 + 99 + 5);
  auto overridden = test::runCli(base + test::quote(dir.file("o.model")) +
                                 " --no-standardise --gamma 0.05 --features hsv,fpfh");
  ASSERT_EQ(overridden.code, 0) << overridden.err;
  auto o = core::Model::load(dir.file("o.model")).value();
  EXPECT_FALSE(o.scaling.enabled());
  EXPECT_DOUBLE_EQ(o.params.gamma, 0.05);
  EXPECT_DOUBLE_EQ(o.params.C, 10.0);  // still from --config best
  EXPECT_EQ(o.dimension(), 36);
  auto paper =
      test::runCli("train --json --dataset " + test::quote(manifest) +
                   " --split 50-50 --max-samples 2000 --out " + test::quote(dir.file("p.model")));
  ASSERT_EQ(paper.code, 0) << paper.err;
  auto p = core::Model::load(dir.file("p.model")).value();
  EXPECT_FALSE(p.scaling.enabled());
  EXPECT_DOUBLE_EQ(p.params.gamma, 0.01);
  EXPECT_DOUBLE_EQ(p.params.C, 100.0);
}

TEST(DatasetCli, TuneWithConfigBestUsesItsFeaturesAndScaling) {
  TempDir dir;
  const std::string manifest = std::string(PEDUNCLE_SOURCE_DIR) + "/datasets/sample/manifest.json";
  auto r = test::runCli(
      "tune --json --config best --out " + test::quote(dir.path().string()) + " --dataset " +
      test::quote(manifest) +
      " --split 50-50 --kernels rbf --gammas 0.002 --Cs 10 --folds 3 --max-samples 1500");
  ASSERT_EQ(r.code, 0) << r.err;
  auto m = core::Model::load(dir.file("best.model"));
  ASSERT_TRUE(m.ok()) << m.error().message();
  EXPECT_EQ(m.value().features.toList(), "hue2,fpfh-ms,context");
  EXPECT_TRUE(m.value().scaling.enabled());
}

TEST(DatasetCli, StatsReportsHueOverlap) {
  const std::string manifest = std::string(PEDUNCLE_SOURCE_DIR) + "/datasets/sample/manifest.json";
  auto r = test::runCli("stats --json --dataset " + test::quote(manifest));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["clouds"], 6);
  EXPECT_GT(j["peduncle_fraction"].get<double>(), 0.0);
  // Peduncles look like green peppers, not like red ones.
  EXPECT_GT(j["peduncle_body_hue_overlap"]["green"].get<double>(),
            j["peduncle_body_hue_overlap"]["red"].get<double>() + 0.3);
}

}  // namespace
