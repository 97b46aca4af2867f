// The first view: the sensor's only for a cloud with a pose and its points in front of it,
// else a view that frames the whole cloud (every point inside the viewport).

#include "peduncle/core/cloud/FirstView.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "TestSupport.h"
#include "peduncle/core/io/CloudIO.h"

using namespace peduncle;

namespace {

/// Share of the cloud's points that project inside a viewport of `aspect` from `v`.
double shareInViewport(const core::LabeledCloud& cloud, const core::FirstView& v, double aspect) {
  const Eigen::Vector3d pos = v.position.cast<double>();
  const Eigen::Vector3d f = (v.focalPoint.cast<double>() - pos).normalized();
  Eigen::Vector3d up = v.viewUp.cast<double>();
  up = (up - up.dot(f) * f).normalized();
  const Eigen::Vector3d right = f.cross(up);
  const double t = std::tan(0.5 * v.viewAngle * 3.14159265358979 / 180.0);
  std::size_t inside = 0;
  for (const auto& p : cloud.positions()) {
    const Eigen::Vector3d d = p.cast<double>() - pos;
    const double z = d.dot(f);
    if (z <= 0)
      continue;
    if (std::abs(d.dot(up) / z) <= t && std::abs(d.dot(right) / z) <= t * aspect)
      ++inside;
  }
  return double(inside) / double(cloud.size());
}

/// A plant-like cloud: a tall stem and a broad, thin curtain of leaves, `n` points around
/// `centre`, thinnest along `thin`.
core::LabeledCloud plant(const Eigen::Vector3f& centre, int thinAxis, std::size_t n = 20000) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  core::LabeledCloud c;
  for (std::size_t i = 0; i < n; ++i) {
    Eigen::Vector3f p(0.3f * u(rng), 0.3f * u(rng), 0.3f * u(rng));
    p[thinAxis] *= 0.05f;
    c.addPoint(centre + p, core::Rgb{40, 160, 40});
  }
  return c;
}

}  // namespace

TEST(FirstView, APoseLessCloudFiftyMetresAwayIsFramedWholly) {
  const auto cloud = plant({50.0f, 20.0f, 3.0f}, 1);
  ASSERT_FALSE(cloud.sensorPose().known());
  for (double aspect : {1.0, 1.6, 0.6}) {
    const auto v = core::firstViewOf(cloud, aspect);
    EXPECT_EQ(v.kind, core::FirstView::Kind::Framed);
    EXPECT_NE(v.description.find("no sensor pose"), std::string::npos) << v.description;
    EXPECT_DOUBLE_EQ(shareInViewport(cloud, v, aspect), 1.0) << aspect;
  }
  // The old first view, from the origin along +z, sees none of it.
  core::FirstView origin;
  origin.position = Eigen::Vector3f::Zero();
  origin.focalPoint = Eigen::Vector3f::UnitZ();
  EXPECT_EQ(shareInViewport(cloud, origin, 1.0), 0.0);
}

TEST(FirstView, LooksAtTheBroadSideFromTheOriginsSide) {
  // Thin along y, lying at y = +5: the camera sits between the origin and the cloud, looking
  // along +y at the broad face; z stays up.
  const auto cloud = plant({0.2f, 5.0f, 0.1f}, 1);
  const auto v = core::firstViewOf(cloud);
  const Eigen::Vector3f dir = (v.focalPoint - v.position).normalized();
  EXPECT_GT(dir.y(), 0.99f);
  EXPECT_LT(v.position.y(), 5.0f);
  EXPECT_GT(v.viewUp.z(), 0.99f);
}

TEST(FirstView, ACloudAroundTheOriginIsFramedToo) {
  const auto cloud = plant({0.0f, 0.0f, 0.0f}, 2);  // flat, thin along z
  const auto v = core::firstViewOf(cloud);
  EXPECT_EQ(v.kind, core::FirstView::Kind::Framed);
  const Eigen::Vector3f dir = (v.focalPoint - v.position).normalized();
  EXPECT_LT(dir.z(), -0.99f);  // looking down on it
  EXPECT_DOUBLE_EQ(shareInViewport(cloud, v, 1.0), 1.0);
}

TEST(FirstView, TheSensorsViewWhenThePoseIsThereAndThePointsInFrontOfIt) {
  auto cloud = plant({0.1f, -0.1f, 1.2f}, 2);
  core::SensorPose pose;
  pose.present = true;
  cloud.setSensorPose(pose);
  const auto v = core::firstViewOf(cloud);
  EXPECT_EQ(v.kind, core::FirstView::Kind::Sensor);
  EXPECT_TRUE(v.position.isZero());
  EXPECT_TRUE((v.focalPoint - v.position).normalized().isApprox(Eigen::Vector3f::UnitZ()));
  EXPECT_TRUE(v.viewUp.isApprox(-Eigen::Vector3f::UnitY()));
  // The same points without the pose, in front of the origin as in a camera's frame: the view
  // from the origin, said to be one without a pose.
  cloud.setSensorPose(core::SensorPose{});
  const auto noPose = core::firstViewOf(cloud);
  EXPECT_EQ(noPose.kind, core::FirstView::Kind::SensorAxes);
  EXPECT_TRUE(noPose.position.isZero());
  EXPECT_NE(noPose.description.find("no sensor pose"), std::string::npos) << noPose.description;
}

TEST(FirstView, APoseWithThePointsBehindItIsNotUsed) {
  auto cloud = plant({0.0f, 0.0f, -2.0f}, 2);
  core::SensorPose pose;
  pose.origin = Eigen::Vector3f(0.0f, 0.0f, 0.0f);
  pose.present = true;
  cloud.setSensorPose(pose);
  const auto v = core::firstViewOf(cloud);
  // The camera axes point the same way as the pose's: nothing to fall back on, so framed.
  EXPECT_EQ(v.kind, core::FirstView::Kind::Framed);
  EXPECT_NE(v.description.find("only 0%"), std::string::npos) << v.description;
  EXPECT_DOUBLE_EQ(shareInViewport(cloud, v, 1.0), 1.0);
}

TEST(FirstView, RealCapturesOpenAtTheirSensorsView) {
  // Kinect capture: organized, default VIEWPOINT, the camera's frame.
  auto milk = core::readCloud(test::dataFile("milk_cartoon_all_small_clorox.pcd"));
  ASSERT_TRUE(milk.ok()) << milk.error().message();
  const auto m = core::firstViewOf(milk.value().cloud);
  EXPECT_EQ(m.kind, core::FirstView::Kind::Sensor) << m.description;
  EXPECT_GT(m.inFront, 0.99);
  // Stereo capture whose VIEWPOINT turns 180 degrees about x: the camera axes are used.
  auto mug = core::readCloud(test::dataFile("table_scene_mug_stereo_textured.pcd"));
  ASSERT_TRUE(mug.ok()) << mug.error().message();
  const auto t = core::firstViewOf(mug.value().cloud);
  EXPECT_EQ(t.kind, core::FirstView::Kind::SensorAxes) << t.description;
  EXPECT_TRUE((t.focalPoint - t.position).normalized().isApprox(Eigen::Vector3f::UnitZ()));
  // The capture moved 50 m away from its sensor: framed, and all of it in view.
  auto moved = milk.value().cloud;
  for (auto& p : moved.positions())
    p += Eigen::Vector3f(50.0f, 0.0f, -30.0f);
  const auto f = core::firstViewOf(moved, 1.5);
  EXPECT_EQ(f.kind, core::FirstView::Kind::Framed) << f.description;
  EXPECT_DOUBLE_EQ(shareInViewport(moved, f, 1.5), 1.0);
}
