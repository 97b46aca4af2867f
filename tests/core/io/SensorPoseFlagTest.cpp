// Whether a file carries a sensor pose at all, and the units scale applied on reading.

#include <gtest/gtest.h>

#include <fstream>

#include "TestSupport.h"
#include "peduncle/core/io/CloudIO.h"
#include "peduncle/core/io/Dataset.h"

using namespace peduncle;

namespace {

core::LoadedCloud read(const std::string& path, const core::ReadOptions& o = {}) {
  auto r = core::readCloud(path, o);
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().message());
  return r.ok() ? std::move(r).value() : core::LoadedCloud{};
}

}  // namespace

TEST(SensorPoseFlag, RealCapturesHaveOne) {
  // Organized with the default VIEWPOINT: the Kinect's own frame.
  const auto milk = read(test::dataFile("milk_cartoon_all_small_clorox.pcd"));
  EXPECT_TRUE(milk.info.hasSensorPose);
  EXPECT_TRUE(milk.cloud.sensorPose().known());
  // A VIEWPOINT other than the default.
  const auto mug = read(test::dataFile("table_scene_mug_stereo_textured.pcd"));
  EXPECT_TRUE(mug.info.hasSensorPose);
}

TEST(SensorPoseFlag, FilesWithoutOneSayNone) {
  test::TempDir dir;
  const auto cloud = test::makeCloud(200, false);
  ASSERT_FALSE(cloud.sensorPose().known());
  for (const char* name : {"none.ply", "none.pcd", "none.xyz"}) {
    const std::string path = dir.file(name);
    ASSERT_TRUE(core::writeCloud(path, cloud).ok());
    const auto back = read(path);
    EXPECT_FALSE(back.info.hasSensorPose) << name;
    EXPECT_FALSE(back.cloud.sensorPose().known()) << name;
  }
  // PCL's default camera element (identity) and an unorganized PCD's default VIEWPOINT say
  // nothing either.
  const std::string ply = dir.file("camera.ply");
  test::writeBytes(ply,
                   "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
                   "property float z\nelement camera 1\nproperty float view_px\n"
                   "property float view_py\nproperty float view_pz\nend_header\n"
                   "50 1 2\n51 1 2\n0 0 0\n");
  EXPECT_FALSE(read(ply).info.hasSensorPose);
  const std::string pcd = dir.file("viewpoint.pcd");
  test::writeBytes(pcd,
                   "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\n"
                   "HEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n50 1 2\n51 1 2\n");
  EXPECT_FALSE(read(pcd).info.hasSensorPose);
  // A camera that is not the identity is a pose.
  test::writeBytes(ply,
                   "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
                   "property float z\nelement camera 1\nproperty float view_px\n"
                   "property float view_py\nproperty float view_pz\nend_header\n"
                   "50 1 2\n51 1 2\n49 0 0\n");
  const auto posed = read(ply);
  EXPECT_TRUE(posed.info.hasSensorPose);
  EXPECT_FLOAT_EQ(posed.cloud.sensorPose().origin.x(), 49.0f);
}

TEST(InputScale, MultipliesPositionsAndTheSensorOrigin) {
  test::TempDir dir;
  auto cloud = test::makeCloud(300, false);
  core::SensorPose pose;
  pose.origin = Eigen::Vector3f(100.0f, -20.0f, 5.0f);
  cloud.setSensorPose(pose);
  const std::string path = dir.file("mm.pcd");
  ASSERT_TRUE(core::writeCloud(path, cloud).ok());
  core::ReadOptions o;
  o.scale = 0.001;
  const auto scaled = read(path, o);
  ASSERT_EQ(scaled.cloud.size(), cloud.size());
  EXPECT_DOUBLE_EQ(scaled.info.scale, 0.001);
  for (std::size_t i = 0; i < cloud.size(); i += 37)
    EXPECT_TRUE(scaled.cloud.positions()[i].isApprox(cloud.positions()[i] * 0.001f));
  EXPECT_TRUE(scaled.cloud.sensorPose().origin.isApprox(Eigen::Vector3f(0.1f, -0.02f, 0.005f)));
  o.scale = -1.0;
  auto bad = core::readCloud(path, o);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().kind, core::ErrorKind::Invalid);
  EXPECT_EQ(bad.error().file, path);
}

TEST(InputScale, AManifestsScaleAppliesToItsCloudAndWinsOverTheDefault) {
  test::TempDir dir;
  const auto cloud = test::makeCloud(100, false);
  ASSERT_TRUE(core::writeCloud(dir.file("a.ply"), cloud).ok());
  ASSERT_TRUE(core::writeCloud(dir.file("b.ply"), cloud).ok());
  test::writeBytes(dir.file("manifest.json"),
                   R"({"version": 1, "clouds": [{"id": "a", "path": "a.ply", "scale": 0.001},
                                                {"id": "b", "path": "b.ply"}]})");
  core::clearInputScales();
  auto d = core::loadManifest(dir.file("manifest.json"));
  ASSERT_TRUE(d.ok()) << d.error().message();
  EXPECT_TRUE(d.value().clouds[0].hasScale);
  EXPECT_DOUBLE_EQ(d.value().clouds[0].scale, 0.001);
  EXPECT_FALSE(d.value().clouds[1].hasScale);
  core::setDefaultInputScale(2.0);
  const auto a = read(d.value().clouds[0].resolvedPath);
  const auto b = read(d.value().clouds[1].resolvedPath);
  core::clearInputScales();
  EXPECT_DOUBLE_EQ(a.info.scale, 0.001);
  EXPECT_DOUBLE_EQ(b.info.scale, 2.0);
  EXPECT_TRUE(a.cloud.positions()[3].isApprox(cloud.positions()[3] * 0.001f));
  // Written back, the scale stays with its cloud.
  ASSERT_TRUE(core::writeManifest(dir.file("again.json"), d.value()).ok());
  const std::string again = test::readBytes(dir.file("again.json"));
  EXPECT_NE(again.find("\"scale\": 0.001"), std::string::npos) << again;
  core::clearInputScales();
  // A scale that is not a factor is refused with the cloud named.
  test::writeBytes(dir.file("bad.json"),
                   R"({"version": 1, "clouds": [{"id": "a", "path": "a.ply", "scale": 0}]})");
  auto bad = core::loadManifest(dir.file("bad.json"));
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().reason.find("cloud 'a' has scale"), std::string::npos)
      << bad.error().reason;
}

TEST(SensorPoseFlag, AnIdentityPoseThatIsThereSurvivesAFlattenedWrite) {
  // The Kinect capture: organized, in the sensor's own frame (an identity pose, present). Its
  // points written to an unorganized PLY, PCD (binary and ascii) keep the pose; read back by
  // PCL, the files are ordinary (the marker is a header comment).
  test::TempDir dir;
  const auto milk = read(test::dataFile("milk_cartoon_all_small_clorox.pcd"));
  ASSERT_TRUE(milk.cloud.sensorPose().present);
  ASSERT_TRUE(milk.cloud.sensorPose().isIdentity());
  core::WriteOptions ascii;
  ascii.ascii = true;
  const std::vector<std::pair<std::string, core::WriteOptions>> files = {
      {"flat.ply", {}}, {"flat.pcd", {}}, {"flat_ascii.ply", ascii}, {"flat_ascii.pcd", ascii}};
  for (const auto& [name, options] : files) {
    const std::string path = dir.file(name);
    ASSERT_TRUE(core::writeCloud(path, milk.cloud, options).ok()) << name;
    const auto back = read(path);
    EXPECT_TRUE(back.info.hasSensorPose) << name;
    EXPECT_TRUE(back.cloud.sensorPose().present) << name;
    EXPECT_TRUE(back.cloud.sensorPose().isIdentity()) << name;
    EXPECT_EQ(back.cloud.size(), milk.cloud.size()) << name;
  }
  // A cloud without a pose still writes none (no marker, no camera element).
  const auto plain = test::makeCloud(50, false);
  const std::string path = dir.file("plain.ply");
  ASSERT_TRUE(core::writeCloud(path, plain).ok());
  const std::string text = test::readBytes(path);
  EXPECT_EQ(text.find("sensor_pose"), std::string::npos);
  EXPECT_EQ(text.find("element camera"), std::string::npos);
}
