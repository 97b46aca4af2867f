#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "SensorCamera.h"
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

TEST(ScreenSelector, BrushTakesTheVisibleSurfaceOnly) {
  std::size_t front = 0;
  const auto points = twoLayers(front);
  core::ScreenSelector s;
  s.setView(points, test::sensorViewProjection(800, 600), 800, 600, 2, 0.01f);
  const auto visible = s.selectCircle(400, 300, 30);
  ASSERT_FALSE(visible.empty());
  for (uint32_t i : visible)
    EXPECT_LT(i, front) << "a hidden point was selected";
  const auto through = s.selectCircle(400, 300, 30, true);
  std::size_t hidden = 0;
  for (uint32_t i : through)
    hidden += i >= front;
  EXPECT_GT(hidden, visible.size() / 3);  // paint-through reaches the back layer
  // Everything selected lies inside the circle on screen (about 30 px = 2.4 cm at 0.4 m).
  for (uint32_t i : visible)
    EXPECT_LT(points[i].head<2>().norm(), 0.03f);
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
