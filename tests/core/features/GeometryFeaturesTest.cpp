#include "peduncle/core/features/GeometryFeatures.h"

#include <gtest/gtest.h>

#include <cmath>

#include "peduncle/core/features/Features.h"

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

TEST(GeometryFeatures, FpfhSeparatesPlaneCylinderAndSphere) {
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

TEST(GeometryFeatures, NormalsPointTowardsTheSensor) {
  const auto s = sphere(0.03f);
  const auto normals = core::estimateNormals(s, 0.01);
  int towards = 0;
  for (std::size_t i = 0; i < s.size(); ++i)
    if (normals[i].dot(-s.positions()[i]) > 0)
      ++towards;
  EXPECT_EQ(towards, static_cast<int>(s.size()));
}

TEST(GeometryFeatures, SparsePointsGetDefinedFallbacksAndNoNaN) {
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

TEST(GeometryFeatures, MultiScaleFpfhHasThreeHistograms) {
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

}  // namespace
