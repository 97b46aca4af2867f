#include <gtest/gtest.h>
#include <pcl/point_types.h>
#include <pcl/point_types_conversion.h>

#include <cmath>
#include <random>

#include "TestSupport.h"
#include "peduncle/core/features/Features.h"
#include "peduncle/core/features/Preprocess.h"
#include "peduncle/core/synth/Synth.h"

using namespace peduncle;

namespace {

// Shapes sampled on a 2 mm grid, seen from a sensor at the origin (points at z ~ 0.4 m).
core::LabeledCloud plane() {
  core::LabeledCloud c;
  for (float x = -0.04f; x <= 0.04f; x += 0.002f)
    for (float y = -0.04f; y <= 0.04f; y += 0.002f)
      c.addPoint({x, y, 0.4f}, {100, 100, 100});
  return c;
}

core::LabeledCloud sphere(float r) {
  core::LabeledCloud c;
  const int n = 6000;
  const float golden = 3.14159265f * (3.0f - std::sqrt(5.0f));
  for (int i = 0; i < n; ++i) {
    const float y = 1.0f - 2.0f * (i + 0.5f) / n;
    const float rad = std::sqrt(1.0f - y * y);
    const float phi = golden * i;
    c.addPoint({r * rad * std::cos(phi), r * y, 0.4f + r * rad * std::sin(phi)}, {1, 2, 3});
  }
  return c;
}

core::LabeledCloud cylinder(float r) {
  core::LabeledCloud c;
  for (float y = -0.04f; y <= 0.04f; y += 0.002f)
    for (float a = 0; a < 2 * 3.14159265f; a += 0.002f / r)
      c.addPoint({r * std::cos(a), y, 0.4f + r * std::sin(a)}, {1, 2, 3});
  return c;
}

/// Mean share of each FPFH block in its middle bin (where flat surfaces put everything),
/// over the points away from the shape's border.
double middleBinShare(const core::LabeledCloud& c, const core::FeatureMatrix& f) {
  double sum = 0;
  int n = 0;
  const Eigen::Vector3f centre = c.bounds().center();
  for (Eigen::Index i = 0; i < f.rows(); ++i) {
    if (std::abs(c.positions()[i].y() - centre.y()) > 0.02f)
      continue;
    if (std::abs(c.positions()[i].x() - centre.x()) > 0.02f && c.bounds().sizes().x() > 0.07f &&
        c.bounds().sizes().z() < 0.01f)
      continue;
    sum += (f.values(i, 3 + 5) + f.values(i, 3 + 16) + f.values(i, 3 + 27)) / 300.0;
    ++n;
  }
  return sum / n;
}

TEST(Features, HsvMatchesPclConvention) {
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

TEST(Features, PaperConfigIs36Columns) {
  core::FeatureConfig cfg;
  EXPECT_EQ(cfg.dimension(), 36);
  EXPECT_EQ(cfg.columnNames().front(), "h");
  EXPECT_EQ(cfg.columnNames().back(), "fpfh_32");
  auto pfh = core::FeatureConfig::fromList("hsv,pfh");
  ASSERT_TRUE(pfh.ok());
  EXPECT_EQ(pfh.value().dimension(), 128);
  EXPECT_FALSE(core::FeatureConfig::fromList("hsv,sift").ok());
  EXPECT_FALSE(core::FeatureConfig::fromList("fpfh,pfh").ok());
  auto back = core::FeatureConfig::fromJson(cfg.toJson());
  ASSERT_TRUE(back.ok());
  EXPECT_TRUE(back.value() == cfg);
}

TEST(Features, FpfhSeparatesPlaneCylinderAndSphere) {
  core::FeatureConfig cfg;
  const auto p = plane(), cy = cylinder(0.02f), s = sphere(0.02f);
  auto fp = core::computeFeatures(p, cfg), fc = core::computeFeatures(cy, cfg),
       fs = core::computeFeatures(s, cfg);
  ASSERT_TRUE(fp.ok() && fc.ok() && fs.ok());
  const double planeShare = middleBinShare(p, fp.value());
  const double cylinderShare = middleBinShare(cy, fc.value());
  const double sphereShare = middleBinShare(s, fs.value());
  // Flat: everything in the middle bins. Curved in one direction: less. In two: least.
  EXPECT_GT(planeShare, 0.95) << planeShare;
  EXPECT_LT(cylinderShare, planeShare - 0.1) << cylinderShare;
  EXPECT_LT(sphereShare, cylinderShare) << sphereShare << " vs " << cylinderShare;
  // Each FPFH block sums to 100.
  for (Eigen::Index i = 0; i < fs.value().rows(); i += 101)
    for (int block = 0; block < 3; ++block)
      EXPECT_NEAR(fs.value().values.row(i).segment(3 + 11 * block, 11).sum(), 100.0f, 0.05f);
}

TEST(Features, NormalsPointTowardsTheSensor) {
  const auto s = sphere(0.03f);
  const auto normals = core::estimateNormals(s, 0.01);
  int towards = 0;
  for (std::size_t i = 0; i < s.size(); ++i)
    if (normals[i].dot(-s.positions()[i]) > 0)
      ++towards;
  EXPECT_EQ(towards, static_cast<int>(s.size()));
}

TEST(Features, SparsePointsGetDefinedFallbacksAndNoNaN) {
  auto c = plane();
  c.addPoint({0.5f, 0.5f, 0.9f}, {1, 2, 3});  // alone: no neighbours within 1 cm
  c.addPoint({-0.5f, 0.5f, 0.9f}, {1, 2, 3});
  c.addPoint({-0.5f, 0.505f, 0.9f}, {1, 2, 3});  // a pair: normal cannot be estimated
  for (const char* list : {"hsv,fpfh", "hsv,pfh"}) {
    auto cfg = core::FeatureConfig::fromList(list).value();
    auto f = core::computeFeatures(c, cfg);
    ASSERT_TRUE(f.ok()) << f.error().message();
    EXPECT_TRUE(f.value().values.allFinite());
    EXPECT_GE(f.value().fallbackNormals, 3u);
    EXPECT_GE(f.value().fallbackHistograms, 1u);
    const auto lone = f.value().values.row(static_cast<Eigen::Index>(c.size() - 3));
    EXPECT_EQ(lone.tail(cfg.dimension() - 3).sum(), 0.0f) << list;
  }
}

TEST(Features, CircularHueMakesRedsNeighbours) {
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

TEST(Features, MultiScaleFpfhHasThreeHistograms) {
  auto cfg = core::FeatureConfig::fromList("hsv,fpfh-ms").value();
  EXPECT_EQ(cfg.dimension(), 3 + 99);
  const auto s = sphere(0.03f);
  auto f = core::computeFeatures(s, cfg).value();
  for (Eigen::Index i = 0; i < f.rows(); i += 211)
    for (int block = 0; block < 9; ++block)
      EXPECT_NEAR(f.values.row(i).segment(3 + 11 * block, 11).sum(), 100.0f, 0.05f);
  // The scales see different neighbourhoods: the histograms are not copies.
  EXPECT_GT((f.values.block(0, 3, f.rows(), 33) - f.values.block(0, 69, f.rows(), 33)).norm(),
            1.0f);
}

TEST(Features, ContextFindsTheFruitWithoutLabels) {
  int found = 0;
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    core::SynthParams p;
    p.seed = seed;
    core::SynthTruth truth;
    auto cloud = core::generatePepperCloud(p, &truth);
    for (auto& l : cloud.labels())
      l = 0;  // no ground truth reaches the features
    auto cleaned = core::preprocess(cloud, core::PreprocessConfig{}).value().cloud;
    auto cfg = core::FeatureConfig::fromList("hsv,context").value();
    auto f = core::computeFeatures(cleaned, cfg);
    ASSERT_TRUE(f.ok()) << f.error().message();
    EXPECT_TRUE(f.value().values.allFinite());
    if (f.value().fruitFound && (f.value().fruitCentre - truth.fruitCentre).norm() < 0.025f)
      ++found;
  }
  EXPECT_GE(found, 4) << "the sphere fit should find the fruit in most scenes";
}

}  // namespace
