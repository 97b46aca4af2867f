// Guards against a brush or lasso that misses front points or takes hidden ones: the brush is
// checked point by point against the camera's own projection, and the depth tolerance on a
// slanted surface and on layers 1-2 cm apart (hidden), as well as 10 cm.
#include <gtest/gtest.h>
#include <pcl/kdtree/kdtree_flann.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <utility>

#include "SensorCamera.h"
#include "TestSupport.h"
#include "peduncle/core/io/CloudIO.h"
#include "peduncle/core/label/ScreenSelector.h"

using namespace peduncle;

namespace {

/// Two parallel 10 x 10 cm grids of points, 2 mm apart: a front one at z = 0.4 m and a hidden
/// one behind it at z = 0.5 m.
std::vector<Eigen::Vector3f> twoLayers(std::size_t& frontCount) {
  std::vector<Eigen::Vector3f> p;
  for (float z : {0.4f, 0.5f}) {
    for (float x = -0.05f; x <= 0.05f; x += 0.002f)
      for (float y = -0.05f; y <= 0.05f; y += 0.002f)
        p.emplace_back(x, y, z);
    if (z == 0.4f)
      frontCount = p.size();
  }
  return p;
}

/// Where the camera puts a point on an 800 x 600 screen (pixel, top-left origin).
Eigen::Vector2f project(const Eigen::Matrix4f& vp, const Eigen::Vector3f& p) {
  const Eigen::Vector4f c = vp * p.homogeneous();
  return {(c.x() / c.w() * 0.5f + 0.5f) * 800.0f, (0.5f - c.y() / c.w() * 0.5f) * 600.0f};
}

/// The brush at (cx, cy) with `radius` px takes every one of `expected` within radius - 1 px and
/// nothing outside radius + 1 px, and nothing that is not in `expected`.
void expectBrushTakes(const std::vector<Eigen::Vector3f>& points,
                      const std::vector<uint32_t>& selected, const std::vector<uint8_t>& expected,
                      const Eigen::Matrix4f& vp, float cx, float cy, float radius) {
  std::vector<uint8_t> taken(points.size(), 0);
  for (uint32_t i : selected)
    taken[i] = 1;
  std::size_t inside = 0, missed = 0, extra = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const float d = (project(vp, points[i]) - Eigen::Vector2f(cx, cy)).norm();
    if (expected[i] && d <= radius - 1) {
      ++inside;
      if (!taken[i] && ++missed <= 5)
        ADD_FAILURE() << "point " << i << " at " << d << " px was not taken";
    }
    if (taken[i] && (!expected[i] || d > radius + 1) && ++extra <= 5)
      ADD_FAILURE() << "point " << i << " at " << d << " px was taken";
  }
  EXPECT_GT(inside, 20u);
  EXPECT_EQ(missed, 0u);
  EXPECT_EQ(extra, 0u);
}

TEST(ScreenSelector, BrushTakesTheVisibleSurfaceOnly) {
  std::size_t front = 0;
  const auto points = twoLayers(front);
  const Eigen::Matrix4f vp = test::sensorViewProjection(800, 600);
  core::ScreenSelector s;
  s.setView(points, vp, 800, 600, 2, 0.01f);
  // With this camera (45 degrees over 600 px) 30 px at 0.4 m is 1.66 cm.
  const float cmPer30px = 0.4f * std::tan(22.5f * 3.14159265f / 180.0f) / 300.0f * 30.0f;
  EXPECT_NEAR(cmPer30px, 0.0166f, 0.0001f);
  const auto visible = s.selectCircle(400, 300, 30);
  std::vector<uint8_t> isFront(points.size(), 0);
  std::fill(isFront.begin(), isFront.begin() + static_cast<std::ptrdiff_t>(front), 1);
  expectBrushTakes(points, visible, isFront, vp, 400, 300, 30);
  for (uint32_t i : visible)
    EXPECT_LT(points[i].head<2>().norm(), cmPer30px + 0.002f);
  // Off centre too, where the brush straddles pixel boundaries differently.
  expectBrushTakes(points, s.selectCircle(437.5f, 261.25f, 12), isFront, vp, 437.5f, 261.25f, 12);

  // Paint-through takes both layers, each where the brush covers it on screen.
  const auto through = s.selectCircle(400, 300, 30, true);
  expectBrushTakes(points, through, std::vector<uint8_t>(points.size(), 1), vp, 400, 300, 30);
}

/// A front grid at z = 0.4 m and a second one `gap` behind it, both 2 mm spacing.
std::vector<Eigen::Vector3f> layersApart(float gap, std::size_t& frontCount) {
  std::vector<Eigen::Vector3f> p;
  for (float z : {0.4f, 0.4f + gap}) {
    for (float x = -0.03f; x <= 0.03f; x += 0.002f)
      for (float y = -0.03f; y <= 0.03f; y += 0.002f)
        p.emplace_back(x, y, z);
    if (frontCount == 0)
      frontCount = p.size();
  }
  return p;
}

TEST(ScreenSelector, DepthToleranceSeparatesLayersOneToTwoCentimetresApart) {
  const Eigen::Matrix4f vp = test::sensorViewProjection(800, 600);
  for (float gap : {0.011f, 0.015f, 0.02f, 0.1f}) {
    SCOPED_TRACE(gap);
    std::size_t front = 0;
    const auto points = layersApart(gap, front);
    core::ScreenSelector s;
    s.setView(points, vp, 800, 600, 2, 0.01f);
    std::vector<uint8_t> isFront(points.size(), 0);
    std::fill(isFront.begin(), isFront.begin() + static_cast<std::ptrdiff_t>(front), 1);
    expectBrushTakes(points, s.selectCircle(400, 300, 25), isFront, vp, 400, 300, 25);
  }
  // Within the tolerance (a layer 6 mm behind, tolerance 1 cm) both count as the surface.
  std::size_t front = 0;
  const auto close = layersApart(0.006f, front);
  core::ScreenSelector s;
  s.setView(close, vp, 800, 600, 2, 0.01f);
  expectBrushTakes(close, s.selectCircle(400, 300, 25), std::vector<uint8_t>(close.size(), 1), vp,
                   400, 300, 25);
  // A tighter tolerance hides it again.
  s.setView(close, vp, 800, 600, 2, 0.004f);
  std::vector<uint8_t> isFront(close.size(), 0);
  std::fill(isFront.begin(), isFront.begin() + static_cast<std::ptrdiff_t>(front), 1);
  expectBrushTakes(close, s.selectCircle(400, 300, 25), isFront, vp, 400, 300, 25);
}

TEST(ScreenSelector, SlantedSurfaceIsTakenWhole) {
  // A plane at 70 degrees to the view direction: depth changes by ~0.3 mm per pixel, so the
  // splatted z-buffer must not hide points of the same surface from each other.
  const Eigen::Matrix4f vp = test::sensorViewProjection(800, 600);
  std::vector<Eigen::Vector3f> points;
  const float slope = std::tan(70.0f * 3.14159265f / 180.0f);
  for (float x = -0.01f; x <= 0.01f; x += 0.0005f)
    for (float y = -0.03f; y <= 0.03f; y += 0.001f)
      points.emplace_back(x, y, 0.4f + slope * x);
  core::ScreenSelector s;
  s.setView(points, vp, 800, 600, 2, 0.01f);
  expectBrushTakes(points, s.selectCircle(400, 300, 20), std::vector<uint8_t>(points.size(), 1), vp,
                   400, 300, 20);
}

TEST(ScreenSelector, LassoAndPick) {
  std::size_t front = 0;
  const auto points = twoLayers(front);
  core::ScreenSelector s;
  s.setView(points, test::sensorViewProjection(800, 600), 800, 600, 2, 0.01f);
  const auto lasso = s.selectPolygon({{300, 200}, {500, 200}, {500, 400}, {300, 400}});
  ASSERT_FALSE(lasso.empty());
  for (uint32_t i : lasso)
    EXPECT_LT(i, front);
  const auto triangle = s.selectPolygon({{300, 200}, {500, 200}, {300, 400}});
  EXPECT_LT(triangle.size(), lasso.size());
  EXPECT_GT(triangle.size(), lasso.size() / 3);
  const int64_t picked = s.pick(400, 300);
  ASSERT_GE(picked, 0);
  EXPECT_LT(static_cast<std::size_t>(picked), front);
  EXPECT_LT(points[static_cast<std::size_t>(picked)].head<2>().norm(), 0.003f);
  EXPECT_EQ(s.pick(5, 5), -1);  // nothing there
}

}  // namespace

TEST(ScreenSelector, HiddenPointsNeitherSelectNorOcclude) {
  std::size_t front = 0;
  const auto points = twoLayers(front);
  std::vector<uint8_t> shown(points.size(), 1);
  std::fill(shown.begin(), shown.begin() + static_cast<std::ptrdiff_t>(front), 0);
  core::ScreenSelector s;
  s.setView(points, test::sensorViewProjection(800, 600), 800, 600, 2, 0.01f, &shown);
  const auto visible = s.selectCircle(400, 300, 30);
  ASSERT_FALSE(visible.empty());
  for (uint32_t i : visible)
    EXPECT_GE(i, front) << "a hidden front point was selected";
  const int64_t picked = s.pick(400, 300);
  ASSERT_GE(picked, 0);
  EXPECT_GE(static_cast<std::size_t>(picked), front);  // the back layer is now the surface
}

namespace {

/// Issue 12's case: a front surface sampled at about 1.7 mm (a jittered grid, as a scan samples
/// it), 8 x 8 cm at z = 0.4 m, and a dense surface 10 cm behind it, 16 x 16 cm at 0.8 mm.
struct SparseFrontDenseBack {
  std::vector<Eigen::Vector3f> points;
  std::size_t front = 0;
  SparseFrontDenseBack() {
    std::mt19937 random(12);
    std::uniform_real_distribution<float> jitter(-0.0003f, 0.0003f);
    for (float x = -0.04f; x <= 0.0401f; x += 0.0017f)
      for (float y = -0.04f; y <= 0.0401f; y += 0.0017f)
        points.emplace_back(x + jitter(random), y + jitter(random), 0.4f + 0.5f * jitter(random));
    front = points.size();
    for (float x = -0.08f; x <= 0.0801f; x += 0.0008f)
      for (float y = -0.08f; y <= 0.0801f; y += 0.0008f)
        points.emplace_back(x, y, 0.5f);
  }
};

/// A camera at the origin looking along +z (-y up) with a vertical field of view of `fovDegrees`.
Eigen::Matrix4f cameraWithFov(float fovDegrees, int width, int height) {
  Eigen::Matrix4f vp = test::sensorViewProjection(width, height);
  const float scale = std::tan(0.5f * 45.0f * 3.14159265f / 180.0f) /
                      std::tan(0.5f * fovDegrees * 3.14159265f / 180.0f);
  vp.row(0) *= scale;
  vp.row(1) *= scale;
  return vp;
}

/// Pixels between neighbouring front points on screen.
float frontGapPixels(const Eigen::Matrix4f& vp, int width) {
  const Eigen::Vector4f a = vp * Eigen::Vector4f(0.0f, 0.0f, 0.4f, 1.0f);
  const Eigen::Vector4f b = vp * Eigen::Vector4f(0.0017f, 0.0f, 0.4f, 1.0f);
  return std::abs(b.x() / b.w() - a.x() / a.w()) * 0.5f * float(width);
}

/// Back points a brush stroke across the front takes (the stroke: radius 20 px at five
/// places along the middle row), and front points within radius - 1 px it misses.
std::pair<std::size_t, std::size_t> strokeAcrossFront(const core::ScreenSelector& s,
                                                      const SparseFrontDenseBack& scene,
                                                      const Eigen::Matrix4f& vp) {
  std::size_t back = 0, missed = 0;
  for (float cx = 360; cx <= 440; cx += 20) {
    std::vector<uint8_t> taken(scene.points.size(), 0);
    for (uint32_t i : s.selectCircle(cx, 300, 20))
      taken[i] = 1;
    for (std::size_t i = 0; i < scene.points.size(); ++i) {
      if (i >= scene.front) {
        back += taken[i];
        continue;
      }
      const float d = (project(vp, scene.points[i]) - Eigen::Vector2f(cx, 300)).norm();
      missed += d <= 19 && !taken[i];
    }
  }
  return {back, missed};
}

}  // namespace

TEST(ScreenSelector, SparseSurfaceIsOpaqueAtAnyZoom) {
  const SparseFrontDenseBack scene;
  const auto spacing = core::ScreenSelector::surfaceSpacing(scene.points);
  ASSERT_EQ(spacing.size(), scene.points.size());
  EXPECT_NEAR(spacing[scene.front / 2], 0.0017f, 0.0006f);
  EXPECT_NEAR(spacing[scene.points.size() - 1000], 0.0008f, 0.0002f);
  // The default view (the front spans most of an 800 x 600 view), then zoomed in until the gaps
  // between front points are several pixels wide.
  for (float fov : {45.0f, 20.0f, 10.0f, 5.0f}) {
    const Eigen::Matrix4f vp = cameraWithFov(fov, 800, 600);
    SCOPED_TRACE("fov " + std::to_string(fov) + " gaps " + std::to_string(frontGapPixels(vp, 800)) +
                 " px");
    core::ScreenSelector s;
    // Without the surface's spacing, points splat by the point size alone: the back shows
    // through the gaps (what the issue saw).
    s.setView(scene.points, vp, 800, 600, 1, 0.01f);
    const auto [backBefore, missedBefore] = strokeAcrossFront(s, scene, vp);
    EXPECT_GT(backBefore, 0u);
    EXPECT_EQ(missedBefore, 0u);
    s.setSpacing(spacing);
    s.setView(scene.points, vp, 800, 600, 1, 0.01f);
    const auto [back, missed] = strokeAcrossFront(s, scene, vp);
    EXPECT_EQ(back, 0u);
    EXPECT_EQ(missed, 0u);
  }
}

TEST(ScreenSelector, SpacingSplatsKeepTheSurfaceBesideTheFrontSelectable) {
  // Beside the front surface the back is what is seen: the brush takes it there, and it stops
  // being taken within one front spacing of the front's edge (no halo wider than the gaps).
  const SparseFrontDenseBack scene;
  const Eigen::Matrix4f vp = cameraWithFov(20.0f, 800, 600);
  core::ScreenSelector s;
  s.setSpacing(core::ScreenSelector::surfaceSpacing(scene.points));
  s.setView(scene.points, vp, 800, 600, 1, 0.01f);
  const float gap = frontGapPixels(vp, 800);
  // The front's right edge on screen.
  float edge = 0;
  for (std::size_t i = 0; i < scene.front; ++i)
    edge = std::max(edge, project(vp, scene.points[i]).x());
  ASSERT_LT(edge + 2 * gap + 40, 800.0f);
  const float cx = edge + 1.5f * gap + 20;
  std::vector<uint8_t> isBack(scene.points.size(), 0);
  std::fill(isBack.begin() + static_cast<std::ptrdiff_t>(scene.front), isBack.end(), 1);
  expectBrushTakes(scene.points, s.selectCircle(cx, 300, 20), isBack, vp, cx, 300, 20);
}

TEST(ScreenSelector, SurfaceSpacingOfTinyClouds) {
  EXPECT_TRUE(core::ScreenSelector::surfaceSpacing({}).empty());
  EXPECT_TRUE(core::ScreenSelector::surfaceSpacing({{0, 0, 0}, {1, 0, 0}}).empty());
  // A spacing of the wrong size is ignored: the points splat by the point size only.
  std::size_t front = 0;
  const auto points = twoLayers(front);
  core::ScreenSelector s;
  s.setSpacing({1.0f, 2.0f});
  const Eigen::Matrix4f vp = test::sensorViewProjection(800, 600);
  s.setView(points, vp, 800, 600, 2, 0.01f);
  std::vector<uint8_t> isFront(points.size(), 0);
  std::fill(isFront.begin(), isFront.begin() + static_cast<std::ptrdiff_t>(front), 1);
  expectBrushTakes(points, s.selectCircle(400, 300, 30), isFront, vp, 400, 300, 30);
}

// The surface spacing (each point's 4th-nearest distance, capped) runs on the features' k-d
// tree: it must equal the same distances from PCL's k-d tree, bit for bit, on the real capture,
// and a cancelled pass returns nothing.
TEST(ScreenSelector, SurfaceSpacingEqualsPclsNeighboursAndCancels) {
  auto loaded = core::readCloud(test::dataFile("milk_cartoon_all_small_clorox.pcd"));
  ASSERT_TRUE(loaded.ok()) << loaded.error().message();
  const auto& points = loaded.value().cloud.positions();
  const auto ours = core::ScreenSelector::surfaceSpacing(points);
  ASSERT_EQ(ours.size(), points.size());
  auto xyz = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  for (const auto& p : points)
    xyz->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(xyz);
  std::vector<float> theirs(points.size());
  std::vector<int> index;
  std::vector<float> squared;
  for (std::size_t i = 0; i < points.size(); ++i) {
    tree.nearestKSearch((*xyz)[i], 5, index, squared);
    theirs[i] = std::sqrt(squared[4]);
  }
  std::vector<float> sorted = theirs;
  std::nth_element(sorted.begin(), sorted.begin() + std::ptrdiff_t(sorted.size() / 2),
                   sorted.end());
  const float cap = 8.0f * sorted[sorted.size() / 2];
  std::size_t different = 0;
  for (std::size_t i = 0; i < points.size(); ++i)
    different += ours[i] != std::min(theirs[i], cap);
  EXPECT_EQ(different, 0u);

  core::Progress progress;
  progress.cancel();
  EXPECT_TRUE(core::ScreenSelector::surfaceSpacing(points, 4, 8.0f, &progress).empty());
}

// What the view draws of a big cloud when the camera stops: one visible point per cell of the
// point size, never one of the hidden layer, and every cell the front covers has its point.
TEST(ScreenSelector, VisiblePointsAreOnePerCoveredCellOfTheFrontSurface) {
  std::vector<Eigen::Vector3f> points;
  std::size_t front = 0;
  for (float z : {0.4f, 0.5f}) {
    for (float x = -0.05f; x <= 0.05f; x += 0.0005f)
      for (float y = -0.05f; y <= 0.05f; y += 0.0005f)
        points.emplace_back(x, y, z);
    if (z == 0.4f)
      front = points.size();
  }
  const Eigen::Matrix4f vp = test::sensorViewProjection(800, 600);
  core::ScreenSelector s;
  s.setView(points, vp, 800, 600, 1, 0.005f);
  for (int cell : {1, 2, 3}) {
    SCOPED_TRACE("cell " + std::to_string(cell));
    const auto shown = s.visiblePoints(cell);
    ASSERT_TRUE(std::is_sorted(shown.begin(), shown.end()));
    std::vector<uint8_t> covered(static_cast<std::size_t>(800 / cell + 1) * (600 / cell + 1), 0);
    auto cellOf = [&](uint32_t i) {
      const Eigen::Vector2f q = project(vp, points[i]);
      return static_cast<std::size_t>(std::floor(q.y())) / cell * (800 / cell + 1) +
             static_cast<std::size_t>(std::floor(q.x())) / cell;
    };
    for (uint32_t i = 0; i < front; ++i)
      covered[cellOf(i)] = 1;
    std::vector<uint8_t> taken(covered.size(), 0);
    for (uint32_t i : shown) {
      EXPECT_LT(i, front) << "a point of the hidden layer is drawn";
      EXPECT_EQ(taken[cellOf(i)]++, 0) << "two points in one cell";
    }
    const auto cells = static_cast<std::size_t>(std::count(covered.begin(), covered.end(), 1));
    EXPECT_EQ(shown.size(), cells);
    // Far fewer than the cloud: the front alone is 40,401 points.
    EXPECT_LT(shown.size(), front / (cell == 1 ? 1 : 3));
  }
}

/// A brush takes the points of the pixels wholly inside its circle without testing each one,
/// and sorts many through a bitmap: what it takes must be what testing every point would. A
/// lasso tests every point, so the brush's circle lies between the lassos of the 720-gons
/// inscribed in it and drawn around it, on the front alone and through the surface.
TEST(ScreenSelector, ABrushTakesWhatALassoOfItsCircleTakes) {
  std::vector<Eigen::Vector3f> points;
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> across(-0.05f, 0.05f), jitter(-0.002f, 0.002f);
  for (float z : {0.4f, 0.41f, 0.5f})
    for (int k = 0; k < 150000; ++k)
      points.emplace_back(across(rng), across(rng), z + jitter(rng));
  std::shuffle(points.begin(), points.end(), rng);  // indices unrelated to pixels
  const Eigen::Matrix4f vp = test::sensorViewProjection(800, 600);
  core::ScreenSelector s;
  s.setView(points, vp, 800, 600, 1, 0.005f);
  const auto polygon = [](float cx, float cy, float r) {
    std::vector<Eigen::Vector2f> v;
    for (int k = 0; k < 720; ++k) {
      const double a = 2 * M_PI * k / 720;
      v.emplace_back(cx + r * std::cos(a), cy + r * std::sin(a));
    }
    return v;
  };
  const double around = 1.0 / std::cos(M_PI / 720);
  std::size_t largest = 0;
  for (bool through : {false, true})
    for (float r : {0.7f, 3.0f, 17.5f, 60.0f, 150.0f})
      for (const Eigen::Vector2f& c :
           {Eigen::Vector2f(400.5f, 300.5f), Eigen::Vector2f(371.25f, 288.8f),
            Eigen::Vector2f(455.9f, 250.1f)}) {
        SCOPED_TRACE("r " + std::to_string(r) + " at " + std::to_string(c.x()) + ", " +
                     std::to_string(c.y()) + (through ? " through" : ""));
        const auto brush = s.selectCircle(c.x(), c.y(), r, through);
        ASSERT_TRUE(std::adjacent_find(brush.begin(), brush.end(),
                                       [](uint32_t a, uint32_t b) { return a >= b; }) ==
                    brush.end())
            << "not ascending and distinct";
        const auto inner = s.selectPolygon(polygon(c.x(), c.y(), r * 0.99999f), through);
        const auto outer =
            s.selectPolygon(polygon(c.x(), c.y(), float(r * around) * 1.00001f), through);
        EXPECT_TRUE(std::includes(brush.begin(), brush.end(), inner.begin(), inner.end()))
            << brush.size() << " taken, " << inner.size() << " inside";
        EXPECT_TRUE(std::includes(outer.begin(), outer.end(), brush.begin(), brush.end()))
            << brush.size() << " taken, " << outer.size() << " within the outer polygon";
        EXPECT_LE(outer.size() - inner.size(), 2u + outer.size() / 10000);
        largest = std::max(largest, brush.size());
      }
  EXPECT_GT(largest, 20000u);  // the bitmap's sort is exercised
}
