// Guards the cut truth file: what is written reads back the same, cuts are placed along the
// centreline, and damaged or hostile files are refused with the field named.

#include <gtest/gtest.h>

#include "TestSupport.h"
#include "peduncle/core/io/TruthFile.h"

namespace peduncle {
namespace {

using test::TempDir;

core::CloudTruth sampleTruth() {
  core::CloudTruth t;
  core::PepperTruth p;
  p.id = 3;
  p.colour = "green";
  p.fruitCentre = {0.01f, 0.02f, 0.45f};
  p.fruitRadius = 0.035f;
  p.centreline = {{0, 0, 0.4f}, {0, -0.01f, 0.4f}, {0.01f, -0.02f, 0.4f}};
  p.stalkRadius = 0.004f;
  p.peduncleVisible = 0.75f;
  p.fruitVisible = 0.3f;
  t.peppers.push_back(p);
  core::placeTruthCuts(t, 0.015);
  return t;
}

TEST(TruthFile, RoundTripsAndPlacesTheCutAlongTheCentreline) {
  TempDir dir;
  const auto t = sampleTruth();
  // 15 mm along: 10 mm down the first segment, then 5 mm into the diagonal one.
  EXPECT_NEAR(t.peppers[0].cutPoint.x(), 0.005f / std::sqrt(2.0f), 1e-6f);
  EXPECT_NEAR(t.peppers[0].cutPoint.y(), -0.01f - 0.005f / std::sqrt(2.0f), 1e-6f);
  EXPECT_TRUE(t.peppers[0].cutAxis.isApprox(Eigen::Vector3f(1, -1, 0).normalized(), 1e-5f));
  EXPECT_NEAR(core::polylineLength(t.peppers[0].centreline), 0.01 + 0.01 * std::sqrt(2.0), 1e-6);
  ASSERT_TRUE(core::writeTruth(dir.file("a.truth.json"), t).ok());
  auto r = core::readTruth(dir.file("a.truth.json"));
  ASSERT_TRUE(r.ok()) << r.error().message();
  const auto& p = r.value().peppers.at(0);
  EXPECT_EQ(p.id, 3);
  EXPECT_EQ(p.colour, "green");
  EXPECT_TRUE(p.fruitCentre.isApprox(t.peppers[0].fruitCentre, 1e-5f));
  EXPECT_EQ(p.centreline.size(), 3u);
  EXPECT_TRUE(p.cutPoint.isApprox(t.peppers[0].cutPoint, 1e-4f));
  EXPECT_NEAR(p.peduncleVisible, 0.75f, 1e-6f);
  EXPECT_DOUBLE_EQ(r.value().cutDistance, 0.015);
  EXPECT_EQ(core::truthPathFor("/data/x/scene_01.ply"), "/data/x/scene_01.truth.json");
}

TEST(TruthFile, RefusesWhatIsNotATruthFileNamingTheField) {
  TempDir dir;
  auto refuse = [&](const std::string& text, const std::string& reason) {
    test::writeBytes(dir.file("t.truth.json"), text);
    auto r = core::readTruth(dir.file("t.truth.json"));
    ASSERT_FALSE(r.ok()) << text;
    EXPECT_NE(r.error().message().find("t.truth.json"), std::string::npos);
    EXPECT_NE(r.error().reason.find(reason), std::string::npos) << r.error().reason;
  };
  const std::string ok = R"("fruit_centre":[0,0,0.4],"cut_point":[0,0,0.4],"cut_axis":[0,-1,0])";
  refuse("", "empty");
  refuse("{", "not valid JSON");
  refuse(R"({"version":2,"peppers":[]})", "version 2");
  refuse(R"({"cut_distance":-1,"peppers":[]})", "cut_distance");
  refuse(R"({"peppers":[{"cut_point":[0,0,0.4],"cut_axis":[0,-1,0]}]})", "fruit_centre");
  refuse(R"({"peppers":[{"fruit_centre":[0,0],"cut_point":[0,0,0.4],"cut_axis":[0,-1,0]}]})",
         "fruit_centre is not an array of 3");
  refuse(R"({"peppers":[{)" + ok.substr(0, ok.size() - 8) + R"([0,0,0]}]})", "zero vector");
  refuse(R"({"peppers":[{"colour":"blue",)" + ok + "}]}", "colour 'blue'");
  refuse(R"({"peppers":[{"centreline":[[0,0,0]],)" + ok + "}]}", "single point");
  refuse(R"({"peppers":[{"stalk_radius":-0.1,)" + ok + "}]}", "stalk_radius");
  refuse(std::string(100000, '[') + std::string(100000, ']'), "nests deeper");
  auto missing = core::readTruth(dir.file("none.truth.json"));
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().reason, "no such file");
}

}  // namespace
}  // namespace peduncle
