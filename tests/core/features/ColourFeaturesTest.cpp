// Guards against HSV that departs from PCL's convention and a circular hue that does not
// make reds near 0 and 360 degrees neighbours.
#include "peduncle/core/features/ColourFeatures.h"

#include <gtest/gtest.h>
#include <pcl/point_types.h>
#include <pcl/point_types_conversion.h>

#include <random>

#include "peduncle/core/features/Features.h"

using namespace peduncle;

namespace {

TEST(ColourFeatures, HsvMatchesPclConvention) {
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> byte(0, 255);
  std::vector<core::Rgb> colours = {{0, 0, 0},   {255, 255, 255}, {255, 0, 0},  {0, 255, 0},
                                    {0, 0, 255}, {255, 0, 1},     {128, 128, 0}};
  for (int i = 0; i < 2000; ++i)
    colours.push_back({static_cast<uint8_t>(byte(rng)), static_cast<uint8_t>(byte(rng)),
                       static_cast<uint8_t>(byte(rng))});
  for (const auto& rgb : colours) {
    pcl::PointXYZRGB in;
    in.r = rgb[0];
    in.g = rgb[1];
    in.b = rgb[2];
    pcl::PointXYZHSV ref;
    pcl::PointXYZRGBtoXYZHSV(in, ref);
    const Eigen::Vector3f hsv = core::rgbToHsv(rgb);
    EXPECT_NEAR(hsv[0], ref.h, 1e-3f) << int(rgb[0]) << " " << int(rgb[1]) << " " << int(rgb[2]);
    EXPECT_NEAR(hsv[1], ref.s, 1e-6f);
    EXPECT_NEAR(hsv[2], ref.v, 1e-6f);
    EXPECT_GE(hsv[0], 0.0f);
    EXPECT_LT(hsv[0], 360.0f);
  }
  EXPECT_NEAR(core::rgbToHsv({0, 255, 0})[0], 120.0f, 1e-4f);
  EXPECT_NEAR(core::rgbToHsv({255, 0, 1})[0], 359.76f, 0.01f);
}

TEST(ColourFeatures, CircularHueMakesRedsNeighbours) {
  core::LabeledCloud c;
  c.addPoint({0, 0, 0.4f}, {255, 0, 8});   // hue ~358
  c.addPoint({0, 0, 0.41f}, {255, 8, 0});  // hue ~2
  auto cfg = core::FeatureConfig::fromList("hue2").value();
  EXPECT_EQ(cfg.dimension(), 4);
  auto f = core::computeFeatures(c, cfg).value();
  const Eigen::Vector4f a = f.values.row(0), b = f.values.row(1);
  EXPECT_LT((a - b).head<2>().norm(), 0.1f);  // 4 degrees apart, not 356
  EXPECT_NEAR(a.head<2>().norm(), 1.0f, 1e-5f);
  EXPECT_EQ(f.columns.front(), "cos_h");
}

}  // namespace
