// End to end on what users bring: clouds without a sensor pose, clouds in millimetres (the
// warning, and --scale or a manifest's scale giving the metres results back), RGB-D frames.

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "CliRunner.h"
#include "TestPng.h"
#include "TestSupport.h"
#include "peduncle/core/io/CloudIO.h"

using namespace peduncle;
using peduncle::test::TempDir;
using test::CliRun;
using test::quote;

namespace {

const std::string kSample = std::string(PEDUNCLE_SOURCE_DIR) + "/datasets/sample/";

nlohmann::json infoJson(const std::string& path, const std::string& extra = "") {
  CliRun r = test::runCli("info --json " + quote(path) + extra);
  EXPECT_EQ(r.code, 0) << r.err;
  return r.code == 0 ? nlohmann::json::parse(r.out) : nlohmann::json{};
}

/// A copy of `from` with every coordinate multiplied by `factor` (millimetres: 1000).
void writeScaled(const std::string& from, const std::string& to, float factor) {
  auto loaded = core::readCloud(from);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message();
  auto cloud = loaded.value().cloud;
  for (auto& p : cloud.positions())
    p *= factor;
  ASSERT_TRUE(core::writeCloud(to, cloud).ok());
}

double aucOf(const CliRun& r) {
  EXPECT_EQ(r.code, 0) << r.err;
  return r.code == 0 ? nlohmann::json::parse(r.out).at("auc_pr").get<double>() : -1.0;
}

}  // namespace

TEST(RealCapturesCli, InfoSaysWhenAFileHasNoSensorPose) {
  const auto none = infoJson(kSample + "sample_01_red.ply");
  EXPECT_EQ(none.at("has_sensor_pose"), false);
  EXPECT_TRUE(none.at("sensor_origin").is_null());
  CliRun text = test::runCli("info " + quote(kSample + "sample_01_red.ply"));
  EXPECT_NE(text.out.find("sensor    none in the file"), std::string::npos) << text.out;

  const auto milk = infoJson(test::dataFile("milk_cartoon_all_small_clorox.pcd"));
  EXPECT_EQ(milk.at("has_sensor_pose"), true);
  EXPECT_EQ(milk.at("sensor_origin"), nlohmann::json({0.0, 0.0, 0.0}));
  const auto mug = infoJson(test::dataFile("table_scene_mug_stereo_textured.pcd"));
  EXPECT_EQ(mug.at("sensor_orientation_wxyz"), nlohmann::json({0.0, 1.0, 0.0, 0.0}));
  CliRun mugText =
      test::runCli("info " + quote(test::dataFile("table_scene_mug_stereo_textured.pcd")));
  EXPECT_NE(mugText.out.find("orientation (w x y z) 0 1 0 0"), std::string::npos) << mugText.out;
}

TEST(RealCapturesCli, MillimetresAreWarnedAboutAndScaleGivesTheMetresResults) {
  TempDir dir;
  // Train in metres; evaluate the same test clouds in metres, in millimetres, and in
  // millimetres read with --scale 0.001 or with the manifest's per-cloud scale.
  const std::string model = dir.file("m.model");
  CliRun train = test::runCli("train --out " + quote(model) + " --max-samples 3000 " +
                              quote(kSample + "sample_01_red.ply") + " " +
                              quote(kSample + "sample_03_green.ply"));
  ASSERT_EQ(train.code, 0) << train.err;
  EXPECT_EQ(train.err.find("warning"), std::string::npos) << train.err;
  writeScaled(kSample + "sample_02_red.ply", dir.file("mm_02.ply"), 1000.0f);
  writeScaled(kSample + "sample_04_green.ply", dir.file("mm_04.ply"), 1000.0f);
  const std::string eval = "evaluate --json --model " + quote(model) + " ";
  const double metres = aucOf(test::runCli(eval + quote(kSample + "sample_02_red.ply") + " " +
                                           quote(kSample + "sample_04_green.ply")));
  CliRun mmRun =
      test::runCli(eval + quote(dir.file("mm_02.ply")) + " " + quote(dir.file("mm_04.ply")));
  const double mm = aucOf(mmRun);
  EXPECT_NE(mmRun.err.find("look like millimetres"), std::string::npos) << mmRun.err;
  EXPECT_NE(mmRun.err.find("--scale 0.001"), std::string::npos) << mmRun.err;
  CliRun fixedRun = test::runCli(eval + "--scale 0.001 " + quote(dir.file("mm_02.ply")) + " " +
                                 quote(dir.file("mm_04.ply")));
  const double fixed = aucOf(fixedRun);
  EXPECT_EQ(fixedRun.err.find("warning"), std::string::npos) << fixedRun.err;
  EXPECT_NEAR(fixed, metres, 0.01);
  EXPECT_GT(std::abs(mm - metres), 0.05) << "metres " << metres << ", mm " << mm;

  test::writeBytes(dir.file("manifest.json"), R"({"version": 1, "clouds": [
      {"id": "a", "path": "mm_02.ply", "colour": "red", "scale": 0.001},
      {"id": "b", "path": "mm_04.ply", "colour": "green", "scale": 0.001}],
      "splits": {"s": {"train": [], "test": ["a", "b"]}}})");
  CliRun manifestRun =
      test::runCli(eval + "--dataset " + quote(dir.file("manifest.json")) + " --split s");
  EXPECT_NEAR(aucOf(manifestRun), fixed, 1e-9);
  EXPECT_EQ(manifestRun.err.find("warning"), std::string::npos) << manifestRun.err;

  // info and convert: the numbers, and a copy in metres.
  const auto before = infoJson(dir.file("mm_02.ply"));
  EXPECT_DOUBLE_EQ(before.at("suggested_scale").get<double>(), 0.001);
  EXPECT_GT(before.at("median_spacing").get<double>(), 0.2);
  CliRun convert = test::runCli("convert " + quote(dir.file("mm_02.ply")) + " " +
                                quote(dir.file("m_02.ply")) + " --scale 0.001");
  ASSERT_EQ(convert.code, 0) << convert.err;
  const auto after = infoJson(dir.file("m_02.ply"));
  EXPECT_TRUE(after.at("units_warning").is_null());
  const auto original = infoJson(kSample + "sample_02_red.ply");
  EXPECT_NEAR(after["bbox"]["max"][2].get<double>(), original["bbox"]["max"][2].get<double>(),
              1e-6);
  EXPECT_EQ(test::runCli("info --scale 0 " + quote(dir.file("mm_02.ply"))).code, 1);
}

TEST(RealCapturesCli, ConvertsAnRgbdFrameIntoAnOrganizedCloud) {
  TempDir dir;
  const int w = 40, h = 30;
  test::writePng(dir.file("c.png"), w, h, 3, false, [](int u, int v, int ch) {
    return ch == 0 ? 6 * u : ch == 1 ? 8 * v : 50;
  });
  test::writePng(dir.file("d.png"), w, h, 1, true,
                 [](int u, int v, int) { return (u < 4 && v < 3) ? 0 : 1200; });
  test::writeBytes(dir.file("k.json"),
                   R"({"fx": 40, "fy": 40, "cx": 19.5, "cy": 14.5, "width": 40, "height": 30})");
  const std::string rgbd = "convert --rgbd " + quote(dir.file("c.png")) + " " +
                           quote(dir.file("d.png")) + " --intrinsics " + quote(dir.file("k.json"));
  CliRun ok = test::runCli(rgbd + " " + quote(dir.file("frame.pcd")));
  ASSERT_EQ(ok.code, 0) << ok.err;
  const auto j = infoJson(dir.file("frame.pcd"));
  EXPECT_EQ(j.at("organized"), true);
  EXPECT_EQ(j.at("width"), w);
  EXPECT_EQ(j.at("height"), h);
  EXPECT_EQ(j.at("dropped"), 12);
  EXPECT_EQ(j.at("has_sensor_pose"), true);
  EXPECT_NEAR(j["bbox"]["min"][2].get<double>(), 1.2, 1e-6);
  EXPECT_NEAR(j["bbox"]["max"][0].get<double>(), (39 - 19.5) * 1.2 / 40, 1e-6);
  // --depth-scale: the same frame in tenths of a millimetre.
  CliRun tenth = test::runCli(rgbd + " --depth-scale 0.0001 " + quote(dir.file("tenth.pcd")));
  ASSERT_EQ(tenth.code, 0) << tenth.err;
  EXPECT_NEAR(infoJson(dir.file("tenth.pcd"))["bbox"]["min"][2].get<double>(), 0.12, 1e-6);

  // Bad input exits 2 naming the file; missing pieces are usage errors.
  test::writePng(dir.file("d8.png"), w, h, 1, false, [](int, int, int) { return 9; });
  CliRun eight =
      test::runCli("convert --rgbd " + quote(dir.file("c.png")) + " " + quote(dir.file("d8.png")) +
                   " --intrinsics " + quote(dir.file("k.json")) + " " + quote(dir.file("x.pcd")));
  EXPECT_EQ(eight.code, 2);
  EXPECT_NE(eight.err.find("d8.png: the depth PNG is 8-bit"), std::string::npos) << eight.err;
  test::writeBytes(dir.file("k2.json"),
                   R"({"fx": 40, "fy": 40, "cx": 19.5, "width": 40, "height": 30})");
  CliRun key =
      test::runCli("convert --rgbd " + quote(dir.file("c.png")) + " " + quote(dir.file("d.png")) +
                   " --intrinsics " + quote(dir.file("k2.json")) + " " + quote(dir.file("x.pcd")));
  EXPECT_EQ(key.code, 2);
  EXPECT_NE(key.err.find("k2.json: missing key 'cy'"), std::string::npos) << key.err;
  EXPECT_EQ(test::runCli("convert --rgbd " + quote(dir.file("c.png")) + " " +
                         quote(dir.file("d.png")) + " " + quote(dir.file("x.pcd")))
                .code,
            1);
  EXPECT_EQ(test::runCli(rgbd + " " + quote(dir.file("x.ply"))).code, 1);
}
