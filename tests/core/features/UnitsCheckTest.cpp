// Units: a cloud in millimetres or centimetres is told apart from one in metres, with the fix.

#include "peduncle/core/features/UnitsCheck.h"

#include <gtest/gtest.h>

#include "TestSupport.h"
#include "peduncle/core/io/CloudIO.h"

using namespace peduncle;

namespace {

core::LabeledCloud scaled(const core::LabeledCloud& c, float s) {
  core::LabeledCloud out = c;
  for (auto& p : out.positions())
    p *= s;
  return out;
}

}  // namespace

TEST(UnitsCheck, TellsMetresMillimetresAndCentimetresApart) {
  // A real capture in metres and a synthetic pepper scan in metres.
  for (const std::string& path :
       {test::dataFile("milk_cartoon_all_small_clorox.pcd"),
        std::string(PEDUNCLE_SOURCE_DIR) + "/datasets/sample/sample_01_red.ply"}) {
    auto loaded = core::readCloud(path);
    ASSERT_TRUE(loaded.ok()) << loaded.error().message();
    const auto& metres = loaded.value().cloud;
    const auto m = core::checkUnits(metres);
    EXPECT_TRUE(m.ok()) << path << ": " << m.warning;
    EXPECT_GT(m.medianSpacing, 0.0002) << path;
    EXPECT_LT(m.medianSpacing, 0.01) << path;

    const auto mm = core::checkUnits(scaled(metres, 1000.0f));
    EXPECT_FALSE(mm.ok()) << path;
    EXPECT_DOUBLE_EQ(mm.suggestedScale, 0.001) << path;
    EXPECT_EQ(mm.units, "millimetres");
    EXPECT_NEAR(mm.medianSpacing, 1000.0 * m.medianSpacing, 0.01 * mm.medianSpacing);
    EXPECT_NE(mm.warning.find("--scale 0.001"), std::string::npos) << mm.warning;

    const auto cm = core::checkUnits(scaled(metres, 100.0f));
    EXPECT_FALSE(cm.ok()) << path;
    EXPECT_DOUBLE_EQ(cm.suggestedScale, 0.01) << path;
    EXPECT_EQ(cm.units, "centimetres");
  }
}

TEST(UnitsCheck, ReadingWithTheSuggestedScaleFixesIt) {
  test::TempDir dir;
  auto loaded =
      core::readCloud(std::string(PEDUNCLE_SOURCE_DIR) + "/datasets/sample/sample_02_red.ply");
  ASSERT_TRUE(loaded.ok());
  const std::string mm = dir.file("mm.ply");
  ASSERT_TRUE(core::writeCloud(mm, scaled(loaded.value().cloud, 1000.0f)).ok());
  auto raw = core::readCloud(mm);
  ASSERT_TRUE(raw.ok());
  const auto before = core::checkUnits(raw.value().cloud);
  ASSERT_FALSE(before.ok());
  core::ReadOptions o;
  o.scale = before.suggestedScale;
  auto fixed = core::readCloud(mm, o);
  ASSERT_TRUE(fixed.ok());
  EXPECT_TRUE(core::checkUnits(fixed.value().cloud).ok());
}

TEST(UnitsCheck, AScanKilometresFromTheOriginIsToldItsPrecision) {
  auto loaded =
      core::readCloud(std::string(PEDUNCLE_SOURCE_DIR) + "/datasets/sample/sample_01_red.ply");
  ASSERT_TRUE(loaded.ok());
  core::LabeledCloud cloud = loaded.value().cloud;
  EXPECT_TRUE(core::checkUnits(cloud).precision.empty());
  // 500 m away: still fine (float steps of 0.06 mm); 5.3 km, as a georeferenced export
  // without its shift: told, with the step there.
  for (auto& p : cloud.positions())
    p += Eigen::Vector3f(0, 500, 0);
  EXPECT_TRUE(core::checkUnits(cloud).precision.empty());
  for (auto& p : cloud.positions())
    p += Eigen::Vector3f(412, 4810, 37);
  const auto far = core::checkUnits(cloud);
  EXPECT_NE(far.precision.find("5.31 km from the origin"), std::string::npos) << far.precision;
  EXPECT_NE(far.precision.find("step by 0.4883 mm"), std::string::npos) << far.precision;
  EXPECT_TRUE(far.ok()) << "the units are still metres: " << far.warning;
}
