// End-to-end `peduncle cutpose` on generated crop-row scenes: guards the JSON contract that
// robot tools consume (names, units, unit vectors, statuses), the --truth evaluation, and the
// refusals (a pepper model given as the detector, a cloud without a truth file, no fruit).

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <set>

#include "CliRunner.h"
#include "TestSupport.h"

using namespace peduncle;
using peduncle::test::TempDir;

namespace {

class CutposeCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir = new TempDir;
    const auto gen = test::runCli("generate --count 2 --peppers 3-4 --seed 4 --clutter low --out " +
                                  test::quote(dir->file("scenes")));
    ASSERT_EQ(gen.code, 0) << gen.err;
    const auto train = test::runCli("train --dataset " + test::quote(manifest()) +
                                    " --split 50-50 --max-samples 4000 --out " +
                                    test::quote(dir->file("det.model")));
    ASSERT_EQ(train.code, 0) << train.err;
  }
  static void TearDownTestSuite() {
    delete dir;
    dir = nullptr;
  }
  static std::string manifest() { return dir->file("scenes") + "/manifest.json"; }
  static TempDir* dir;
};
TempDir* CutposeCli::dir = nullptr;

TEST_F(CutposeCli, JsonHasTheContractNamesAndUnitVectors) {
  const auto r =
      test::runCli("cutpose --model " + test::quote(dir->file("det.model")) +
                   " --json --truth --dataset " + test::quote(manifest()) +
                   " --split 50-50 --subset train --out " + test::quote(dir->file("poses.json")));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j.at("clouds").size(), 1u);
  const auto& c = j["clouds"][0];
  EXPECT_NE(c.at("file").get<std::string>().find("cloud_001"), std::string::npos);
  EXPECT_GT(c.at("seconds").get<double>(), 0.0);
  const std::set<std::string> statuses{"ok", "no_peduncle", "occluded", "ambiguous"};
  ASSERT_GE(c.at("peppers").size(), 2u);
  std::size_t ok = 0;
  for (const auto& p : c["peppers"]) {
    EXPECT_TRUE(statuses.count(p.at("status").get<std::string>())) << p;
    EXPECT_TRUE(p.at("id").is_number_integer());
    EXPECT_TRUE(p.at("support").is_number_integer());
    const double conf = p.at("confidence").get<double>();
    EXPECT_GE(conf, 0.0);
    EXPECT_LE(conf, 1.0);
    EXPECT_EQ(p.at("fruit_centre").size(), 3u);
    if (p["status"] != "ok") {
      EXPECT_TRUE(p.at("cut_point").is_null());
      EXPECT_FALSE(p.at("reason").get<std::string>().empty());
      continue;
    }
    ++ok;
    for (const char* key : {"axis", "approach"}) {
      const auto v = p.at(key).get<std::vector<double>>();
      ASSERT_EQ(v.size(), 3u);
      EXPECT_NEAR(std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]), 1.0, 1e-5) << key;
    }
    // Metres, in the cloud's frame: the cut is 0.3-0.8 m in front of the camera.
    const auto cut = p.at("cut_point").get<std::vector<double>>();
    EXPECT_GT(cut[2], 0.3);
    EXPECT_LT(cut[2], 0.8);
  }
  EXPECT_GE(ok, 1u);
  // --truth: one entry per true pepper, and the summary agrees with the entries.
  const auto& truth = c.at("truth");
  std::size_t counted = 0, succeeded = 0;
  for (const auto& t : truth) {
    counted += t.at("counted").get<bool>();
    succeeded += t.at("counted").get<bool>() && t.at("success").get<bool>();
    if (t.at("success").get<bool>()) {
      EXPECT_EQ(t.at("status"), "ok");
      EXPECT_LE(t.at("axis_error_deg").get<double>(), 20.0);
      EXPECT_GT(t.at("along_mm").get<double>(), 0.0);
    }
  }
  const auto& ev = j.at("evaluation");
  EXPECT_EQ(ev.at("counted").get<std::size_t>(), counted);
  EXPECT_EQ(ev.at("succeeded").get<std::size_t>(), succeeded);
  EXPECT_TRUE(ev.at("by_colour").is_object());
  EXPECT_TRUE(ev.at("by_occlusion").is_object());
  // --out holds the same object.
  EXPECT_EQ(nlohmann::json::parse(test::readBytes(dir->file("poses.json"))), j);
}

TEST_F(CutposeCli, PaintedDetectionsDoNotDependOnTheThreshold) {
  // --detections labels: the painted peduncle is the detections whatever --threshold says (a
  // threshold below the stand-in scores once made every point a detection).
  const std::string cloud = dir->file("scenes") + "/cloud_001.ply";
  std::vector<nlohmann::json> peppers;
  for (const char* t : {"-1.4", "0.5", "-5"}) {
    const auto r = test::runCli("cutpose --model " + test::quote(dir->file("det.model")) +
                                " --detections labels --fruit labels --json --threshold=" + t +
                                " " + test::quote(cloud));
    ASSERT_EQ(r.code, 0) << r.err;
    auto p = nlohmann::json::parse(r.out).at("clouds").at(0).at("peppers");
    for (auto& pepper : p)
      pepper.erase("seconds");
    peppers.push_back(p);
  }
  std::size_t ok = 0;
  for (const auto& p : peppers[0])
    ok += p.at("status") == "ok";
  EXPECT_GE(ok, 2u) << peppers[0];  // all three peduncles are in view in this cloud
  EXPECT_EQ(peppers[1], peppers[0]);
  EXPECT_EQ(peppers[2], peppers[0]);
}

TEST_F(CutposeCli, RefusesWhatItCannotUse) {
  const std::string cloud = dir->file("scenes") + "/cloud_001.ply";
  // A pepper model as the detector.
  auto pepper = test::runCli("train --target pepper --max-samples 2000 --out " +
                             test::quote(dir->file("pepper.model")) + " " + test::quote(cloud));
  ASSERT_EQ(pepper.code, 0) << pepper.err;
  auto r = test::runCli("cutpose --model " + test::quote(dir->file("pepper.model")) + " " +
                        test::quote(cloud));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("pepper model"), std::string::npos) << r.err;
  // The pepper model in its place works, and is used.
  r = test::runCli("cutpose --json --model " + test::quote(dir->file("det.model")) +
                   " --pepper-model " + test::quote(dir->file("pepper.model")) + " " +
                   test::quote(cloud));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["clouds"][0]["fruit_source"], "model");
  // --truth on a cloud without a truth file names the file it looked for.
  const std::string bare = dir->file("bare.ply");
  ASSERT_EQ(test::runCli("convert " + test::quote(cloud) + " " + test::quote(bare)).code, 0);
  r = test::runCli("cutpose --truth --model " + test::quote(dir->file("det.model")) + " " +
                   test::quote(bare));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("bare.truth.json"), std::string::npos) << r.err;
  // No painted peppers and no pepper model: says what to give.
  const std::string unlabelled = dir->file("unlabelled.ply");
  ASSERT_EQ(test::runCli("convert " + test::quote(cloud) + " " + test::quote(unlabelled) +
                         " --map 1=0,2=0,3=0")
                .code,
            0);
  r = test::runCli("cutpose --model " + test::quote(dir->file("det.model")) + " " +
                   test::quote(unlabelled));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--target pepper"), std::string::npos) << r.err;
}

/// A report without its timings: what a plan's collect must give as a local run does.
nlohmann::json withoutTimes(nlohmann::json j) {
  for (auto& c : j["clouds"]) {
    c.erase("seconds");
    c.erase("seconds_scores_to_poses");
  }
  return j;
}

TEST_F(CutposeCli, PlanCellsOneByOneEqualALocalRun) {
  // Every cloud of the manifest, named on the command line, with the truth evaluation.
  const auto m = nlohmann::json::parse(test::readBytes(manifest()));
  std::string clouds;
  for (const auto& c : m["clouds"])
    clouds += " " + test::quote(dir->file("scenes/" + c["path"].get<std::string>()));
  const std::string common =
      "cutpose --truth --model " + test::quote(dir->file("det.model")) + clouds;
  TempDir here;
  const auto local = test::runCli(common + " --json --out " + test::quote(here.file("local.json")));
  ASSERT_EQ(local.code, 0) << local.err;
  const std::string plan = here.file("plan");
  const auto planned = test::runCli(common + " --json --plan " + test::quote(plan));
  ASSERT_EQ(planned.code, 0) << planned.err;
  const std::size_t n = m["clouds"].size();
  ASSERT_GE(n, 2u);
  EXPECT_EQ(nlohmann::json::parse(planned.out)["tasks"], n);
  EXPECT_NE(test::readBytes(plan + "/cutpose.sbatch")
                .find("#SBATCH --array=0-" + std::to_string(n - 1) + "\n"),
            std::string::npos);
  // The last cloud first; the first one held back: collect names it and the resubmit line.
  for (std::size_t k = n; k-- > 1;)
    ASSERT_EQ(
        test::runCli("cutpose --plan " + test::quote(plan) + " --cell " + std::to_string(k)).code,
        0);
  auto partial = test::runCli("cutpose --collect " + test::quote(plan) + " --resubmit");
  EXPECT_EQ(partial.code, 2);
  EXPECT_NE(partial.err.find("missing cloud 0"), std::string::npos) << partial.err;
  EXPECT_NE(partial.out.find("sbatch --array=0 "), std::string::npos) << partial.out;
  ASSERT_EQ(test::runCli("cutpose --plan " + test::quote(plan) + " --cell 0").code, 0);
  const auto collected = test::runCli("cutpose --json --collect " + test::quote(plan));
  ASSERT_EQ(collected.code, 0) << collected.err;

  const auto a = withoutTimes(nlohmann::json::parse(collected.out));
  const auto b = withoutTimes(nlohmann::json::parse(local.out));
  ASSERT_TRUE(b.contains("evaluation"));
  EXPECT_EQ(a["clouds"].size(), n);
  EXPECT_EQ(a, b);  // every pose of every cloud, and the dataset's evaluation
  // The file collect writes is the report it printed, as the local --out is.
  EXPECT_EQ(withoutTimes(nlohmann::json::parse(test::readBytes(plan + "/cutpose.json"))), a);
  EXPECT_EQ(withoutTimes(nlohmann::json::parse(test::readBytes(here.file("local.json")))), b);
}

}  // namespace
