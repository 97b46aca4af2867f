// A dataset with its own five-class schema (remapped ids, a target and an ignored class)
// through train and evaluate, with --target / --ignore on top; and a cloud with an id outside
// the schema, which is reported by number.

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "CliRunner.h"
#include "TestSupport.h"
#include "peduncle/core/detector/Model.h"
#include "peduncle/core/io/CloudIO.h"
#include "peduncle/core/io/Dataset.h"

using namespace peduncle;
using peduncle::test::TempDir;

namespace {

// Paper ids 1 pepper, 2 peduncle, 3 other become fruit 11, peduncle 12, and leaf 13 / stem 14 /
// background 15 for "other" points (by index: every fifth background, then alternating).
uint32_t remap(uint32_t paper, std::size_t i) {
  switch (paper) {
    case 1:
      return 11;
    case 2:
      return 12;
    case 3:
      return i % 5 == 0 ? 15 : (i % 2 ? 13 : 14);
    default:
      return paper;
  }
}

const char* kLabels = R"([
  {"id": 11, "name": "fruit", "colour": [230, 40, 40], "key": "1"},
  {"id": 12, "name": "peduncle", "colour": [255, 215, 0], "key": "2"},
  {"id": 13, "name": "leaf", "colour": [60, 180, 75], "key": "3"},
  {"id": 14, "name": "stem", "colour": [170, 110, 40], "key": "4"},
  {"id": 15, "name": "background", "colour": [90, 90, 90], "key": "5"}])";

struct FiveClassDataset {
  TempDir dir;
  std::string paperManifest, manifest;
  /// Per id, the points of the 50-50 test clouds.
  std::map<uint32_t, std::size_t> testCounts;

  FiveClassDataset() {
    const std::string paper = dir.file("paper");
    auto gen = test::runCli("generate --out " + test::quote(paper) + " --count 4 --seed 3");
    EXPECT_EQ(gen.code, 0) << gen.err;
    paperManifest = paper + "/manifest.json";
    auto d = core::loadManifest(paperManifest).value();
    const std::string own = dir.file("own");
    std::filesystem::create_directories(own);
    const auto& test = d.splits.at("50-50").test;
    for (const auto& c : d.clouds) {
      auto cloud = core::readCloud(c.resolvedPath).value().cloud;
      for (std::size_t i = 0; i < cloud.size(); ++i) {
        cloud.labels()[i] = remap(cloud.labels()[i], i);
        if (std::find(test.begin(), test.end(), c.id) != test.end())
          ++testCounts[cloud.labels()[i]];
      }
      EXPECT_TRUE(core::writeCloud(own + "/" + c.path, cloud).ok());
    }
    auto j = nlohmann::json::parse(test::readBytes(paperManifest));
    j["labels"] = nlohmann::json::parse(kLabels);
    j["target"] = "peduncle";
    j["ignore"] = {"background"};
    for (auto& c : j["clouds"])
      c.erase("truth");
    manifest = own + "/manifest.json";
    test::writeBytes(manifest, j.dump(2));
  }
};

// No voxel grid or outlier removal: every labelled point is one row, so counts are exact.
const char* kExact = " --voxel 0 --sor off --features hsv,fpfh";
const char* kExactEval = " --voxel 0 --sor off";

TEST(SchemaCli, FiveClassDatasetTrainsAndEvaluatesItsOwnTargetAndIgnore) {
  FiveClassDataset data;
  const std::string model = data.dir.file("own.model");
  auto train =
      test::runCli("train --json --dataset " + test::quote(data.manifest) +
                   " --split 50-50 --max-samples 4000 --out " + test::quote(model) + kExact);
  ASSERT_EQ(train.code, 0) << train.err;
  const auto tj = nlohmann::json::parse(train.out);
  EXPECT_EQ(tj["target"], "peduncle");
  EXPECT_EQ(tj["ignore"], nlohmann::json::array({"background"}));
  // The model file records the roles, by id and name.
  auto m = core::Model::load(model);
  ASSERT_TRUE(m.ok()) << m.error().message();
  EXPECT_EQ(m.value().positiveLabel, 12u);
  EXPECT_EQ(m.value().roles().negatives, (std::vector<uint32_t>{11, 13, 14}));
  EXPECT_EQ(m.value().roles().ignored, (std::vector<uint32_t>{15}));
  EXPECT_EQ(m.value().className(13), "leaf");

  // evaluate applies the model's roles: background points are not scored.
  auto eval = test::runCli("evaluate --json --dataset " + test::quote(data.manifest) +
                           " --split 50-50 --model " + test::quote(model) + kExactEval);
  ASSERT_EQ(eval.code, 0) << eval.err;
  auto ej = nlohmann::json::parse(eval.out);
  const auto& n = data.testCounts;
  EXPECT_EQ(ej["points"], n.at(11) + n.at(12) + n.at(13) + n.at(14));
  EXPECT_EQ(ej["positives"], n.at(12));
  EXPECT_EQ(ej["target"], "peduncle");
  EXPECT_GT(ej["auc_pr"].get<double>(), 0.2);

  // --ignore on top: leaf too.
  auto noLeaf = test::runCli("evaluate --json --dataset " + test::quote(data.manifest) +
                             " --split 50-50 --ignore background,leaf --model " +
                             test::quote(model) + kExactEval);
  ASSERT_EQ(noLeaf.code, 0) << noLeaf.err;
  ej = nlohmann::json::parse(noLeaf.out);
  EXPECT_EQ(ej["points"], n.at(11) + n.at(12) + n.at(14));
  EXPECT_EQ(ej["ignore"], nlohmann::json::array({"background", "leaf"}));

  // --target fruit scores the fruit as positive, with a warning that the model finds peduncles.
  auto fruit =
      test::runCli("evaluate --json --dataset " + test::quote(data.manifest) +
                   " --split 50-50 --target fruit --model " + test::quote(model) + kExactEval);
  ASSERT_EQ(fruit.code, 0) << fruit.err;
  EXPECT_NE(fruit.err.find("not the class the model was trained to find (peduncle)"),
            std::string::npos)
      << fruit.err;
  EXPECT_EQ(nlohmann::json::parse(fruit.out)["positives"], n.at(11));

  // An unknown class is a usage error naming it and the schema.
  auto bad = test::runCli("train --dataset " + test::quote(data.manifest) +
                          " --split 50-50 --target pepper --out " + test::quote(model));
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.err.find("'pepper' is not in the schema"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("11 fruit"), std::string::npos) << bad.err;
}

TEST(SchemaCli, TheSameRolesUnderOtherIdsTrainTheSameModel) {
  // Without `ignore`, the five classes are the paper's three under other ids (fruit = pepper,
  // leaf + stem + background = other): the same points, the same fit, the same scores.
  FiveClassDataset data;
  auto j = nlohmann::json::parse(test::readBytes(data.manifest));
  j.erase("ignore");
  test::writeBytes(data.manifest, j.dump(2));
  const std::string own = data.dir.file("own.model"), paper = data.dir.file("paper.model");
  for (const auto& [manifest, out] :
       {std::pair{data.manifest, own}, std::pair{data.paperManifest, paper}}) {
    auto r = test::runCli("train --json --dataset " + test::quote(manifest) +
                          " --split 50-50 --max-samples 3000 --out " + test::quote(out) + kExact);
    ASSERT_EQ(r.code, 0) << r.err;
  }
  auto a = test::runCli("evaluate --json --dataset " + test::quote(data.manifest) +
                        " --split 50-50 --model " + test::quote(own) + kExactEval);
  auto b = test::runCli("evaluate --json --dataset " + test::quote(data.paperManifest) +
                        " --split 50-50 --model " + test::quote(paper) + kExactEval);
  ASSERT_EQ(a.code, 0) << a.err;
  ASSERT_EQ(b.code, 0) << b.err;
  const auto ja = nlohmann::json::parse(a.out), jb = nlohmann::json::parse(b.out);
  EXPECT_EQ(ja["points"], jb["points"]);
  EXPECT_EQ(ja["positives"], jb["positives"]);
  EXPECT_DOUBLE_EQ(ja["auc_pr"].get<double>(), jb["auc_pr"].get<double>());
}

TEST(SchemaCli, IdsOutsideTheSchemaAreReportedByNumber) {
  FiveClassDataset data;
  auto d = core::loadManifest(data.manifest).value();
  const std::string path = d.clouds.front().resolvedPath;
  core::ReadOptions lax;
  lax.validateLabels = false;
  auto cloud = core::readCloud(path, lax).value().cloud;
  for (std::size_t i = 0; i < 7; ++i)
    cloud.labels()[i] = 9;
  ASSERT_TRUE(core::writeCloud(path, cloud).ok());
  auto r = test::runCli("train --dataset " + test::quote(data.manifest) + " --split 50-50 --out " +
                        test::quote(data.dir.file("m.model")) + kExact);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("9 (7 points)"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("15 background"), std::string::npos) << r.err;
  // A standalone cloud with a labels.json beside it reads with that schema.
  const std::string alone = data.dir.file("alone");
  std::filesystem::create_directories(alone);
  auto own = core::readCloud(d.clouds.back().resolvedPath, lax).value().cloud;
  ASSERT_TRUE(core::writeCloud(alone + "/scan.ply", own).ok());
  const std::string model = data.dir.file("own.model");
  // A class not in the schema cannot be ignored either: 9 is not a class, only an id.
  ASSERT_EQ(
      test::runCli("train --dataset " + test::quote(data.manifest) +
                   " --split 50-50 --ignore background,9 --out " + test::quote(model) + kExact)
          .code,
      1);
  // Without a labels.json beside it the cloud's ids 11..15 are foreign to the paper's schema.
  auto foreign = test::runCli("train --out " + test::quote(model) + " " +
                              test::quote(alone + "/scan.ply") + kExact);
  EXPECT_EQ(foreign.code, 2);
  EXPECT_NE(foreign.err.find("outside the label schema"), std::string::npos) << foreign.err;
  test::writeBytes(alone + "/labels.json", std::string("{\"classes\": ") + kLabels + "}");
  auto train = test::runCli("train --json --target peduncle --out " + test::quote(model) + " " +
                            test::quote(alone + "/scan.ply") + kExact);
  ASSERT_EQ(train.code, 0) << train.err;
  EXPECT_EQ(nlohmann::json::parse(train.out)["target"], "peduncle");
}

}  // namespace

TEST(SchemaCli, TuneAndCutposeTakeTheDatasetsClassesAndTheFlags) {
  FiveClassDataset data;
  // tune: a one-cell grid on the dataset's target; best.model records the roles.
  const std::string out = data.dir.file("tune");
  auto tune = test::runCli("tune --json --dataset " + test::quote(data.manifest) +
                           " --split 50-50 --kernels rbf --gammas 0.01 --Cs 10 --folds 2 "
                           "--max-samples 1500 --ignore background,leaf --out " +
                           test::quote(out) + kExact);
  ASSERT_EQ(tune.code, 0) << tune.err;
  auto best = core::Model::load(out + "/best.model");
  ASSERT_TRUE(best.ok()) << best.error().message();
  EXPECT_EQ(best.value().positiveLabel, 12u);
  EXPECT_EQ(best.value().roles().negatives, (std::vector<uint32_t>{11, 14}));
  EXPECT_EQ(best.value().roles().ignored, (std::vector<uint32_t>{15, 13}));
  EXPECT_EQ(best.value().className(14), "stem");
  // An unknown class is a usage error; a plan with a user's classes is refused (it would run
  // the paper's).
  auto unknown = test::runCli("tune --dataset " + test::quote(data.manifest) +
                              " --split 50-50 --target pepper --out " + test::quote(out));
  EXPECT_EQ(unknown.code, 1);
  EXPECT_NE(unknown.err.find("'pepper' is not in the schema"), std::string::npos) << unknown.err;
  auto plan = test::runCli("tune --dataset " + test::quote(data.manifest) +
                           " --split 50-50 --plan " + test::quote(data.dir.file("plan")));
  EXPECT_EQ(plan.code, 1);
  EXPECT_NE(plan.err.find("--plan runs the paper's classes only"), std::string::npos) << plan.err;

  // cutpose: the stalk is the target (12), the fruit the schema's fruit class (named "fruit",
  // 11). With the painted labels as detections, the cuts come from the labels alone.
  // Trains a detector on `manifest` (no voxel grid: every point stays) and counts the peppers
  // cutpose cuts from the painted labels.
  auto cutsFrom = [&](const std::string& manifest, const std::string& model) -> long {
    if (test::runCli("train --dataset " + test::quote(manifest) +
                     " --split 50-50 --max-samples 2000 --out " + test::quote(model) + kExact)
            .code != 0)
      return -1;
    auto cuts = test::runCli("cutpose --json --dataset " + test::quote(manifest) +
                             " --split 50-50 --subset test --fruit labels --detections labels "
                             "--model " +
                             test::quote(model));
    EXPECT_EQ(cuts.code, 0) << cuts.err;
    if (cuts.code != 0)
      return -1;
    long found = 0;
    const auto j = nlohmann::json::parse(cuts.out);  // kept alive for the loop
    for (const auto& c : j["clouds"])
      for (const auto& p : c["peppers"])
        found += p["status"] == "ok";
    EXPECT_GT(found, 0) << cuts.out;
    return found;
  };
  const std::string model = data.dir.file("own.model");
  const long found = cutsFrom(data.manifest, model);
  // The same clouds under the paper's ids cut the same peppers.
  EXPECT_EQ(found, cutsFrom(data.paperManifest, data.dir.file("paper.model")));
  // --target fruit: the peduncle model is not a fruit detector.
  auto wrong =
      test::runCli("cutpose --dataset " + test::quote(data.manifest) +
                   " --split 50-50 --subset test --target fruit --model " + test::quote(model));
  EXPECT_EQ(wrong.code, 2);
  EXPECT_NE(wrong.err.find("wants the detector of 'fruit'"), std::string::npos) << wrong.err;
  // A schema without a fruit class cannot cut.
  auto j = nlohmann::json::parse(test::readBytes(data.manifest));
  j["labels"][0]["name"] = "capsicum";
  test::writeBytes(data.manifest, j.dump(2));
  auto noFruit = test::runCli("cutpose --dataset " + test::quote(data.manifest) +
                              " --split 50-50 --subset test --model " + test::quote(model));
  EXPECT_EQ(noFruit.code, 1);
  EXPECT_NE(noFruit.err.find("no fruit class"), std::string::npos) << noFruit.err;
}
