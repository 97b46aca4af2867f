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
