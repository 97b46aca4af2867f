// Cross-checks against PCL's own readers and writers: the real captures, and files each side
// writes for the other.

#include <gtest/gtest.h>
#include <pcl/common/point_tests.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include "TestSupport.h"
#include "peduncle/core/io/CloudIO.h"

using namespace peduncle;
using peduncle::test::TempDir;

namespace {

class RealCapture : public ::testing::TestWithParam<const char*> {};

TEST_P(RealCapture, PointCountAfterDroppingNaNsMatchesPcl) {
  const std::string path = test::dataFile(GetParam());
  pcl::PointCloud<pcl::PointXYZRGBA> reference;
  ASSERT_EQ(pcl::io::loadPCDFile(path, reference), 0);
  std::size_t finite = 0;
  std::vector<std::size_t> finiteIndex;
  for (std::size_t i = 0; i < reference.size(); ++i)
    if (pcl::isFinite(reference[i])) {
      ++finite;
      finiteIndex.push_back(i);
    }

  auto r = core::readCloud(path);
  ASSERT_TRUE(r.ok()) << r.error().message();
  const auto& c = r.value().cloud;
  EXPECT_EQ(c.size(), finite);
  EXPECT_EQ(r.value().info.dropped, reference.size() - finite);
  EXPECT_EQ(r.value().info.width, reference.width);
  EXPECT_EQ(r.value().info.height, reference.height);
  EXPECT_EQ(r.value().info.encoding, "binary_compressed");
  EXPECT_GT(r.value().info.dropped, 0u);  // real holes
  // Every kept point equals PCL's, in order.
  ASSERT_EQ(finiteIndex.size(), c.size());
  for (std::size_t k = 0; k < c.size(); k += 97) {
    const auto& p = reference[finiteIndex[k]];
    EXPECT_EQ(c.positions()[k], Eigen::Vector3f(p.x, p.y, p.z)) << k;
    EXPECT_EQ(c.colours()[k], (core::Rgb{p.r, p.g, p.b})) << k;
  }
  EXPECT_TRUE(c.sensorPose().origin.isApprox(reference.sensor_origin_.head<3>()));
}

INSTANTIATE_TEST_SUITE_P(Captures, RealCapture,
                         ::testing::Values("milk_cartoon_all_small_clorox.pcd",
                                           "table_scene_mug_stereo_textured.pcd"));

TEST(PclInterop, PclReadsWhatWeWrite) {
  TempDir dir;
  auto cloud = test::makeCloud(777, false);
  core::SensorPose pose;
  pose.origin = Eigen::Vector3f(0.25f, 0.5f, -0.125f);
  pose.orientation =
      Eigen::Quaternionf(Eigen::AngleAxisf(0.9f, Eigen::Vector3f(1, 0, 1).normalized()));
  cloud.setSensorPose(pose);
  core::WriteOptions binary, ascii, compressed;
  ascii.ascii = true;
  compressed.pcdEncoding = core::PcdEncoding::BinaryCompressed;
  for (const auto& [name, options] :
       {std::pair{"b.pcd", binary}, std::pair{"a.pcd", ascii}, std::pair{"c.pcd", compressed},
        std::pair{"b.ply", binary}, std::pair{"a.ply", ascii}}) {
    const std::string path = dir.file(name);
    ASSERT_TRUE(core::writeCloud(path, cloud, options).ok());
    pcl::PointCloud<pcl::PointXYZRGBL> theirs;
    const bool ply = std::string(name).find(".ply") != std::string::npos;
    ASSERT_EQ(ply ? pcl::io::loadPLYFile(path, theirs) : pcl::io::loadPCDFile(path, theirs), 0)
        << name;
    ASSERT_EQ(theirs.size(), cloud.size()) << name;
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const auto& p = theirs[i];
      ASSERT_EQ(Eigen::Vector3f(p.x, p.y, p.z), cloud.positions()[i]) << name << " " << i;
      ASSERT_EQ((core::Rgb{p.r, p.g, p.b}), cloud.colours()[i]) << name << " " << i;
      ASSERT_EQ(p.label, cloud.labels()[i]) << name << " " << i;
    }
    // PCL 1.13's PLY reader never restores the camera element's pose (not even from files its
    // own writer made), so the pose is compared for PCD only.
    if (!ply) {
      EXPECT_TRUE(theirs.sensor_origin_.head<3>().isApprox(pose.origin, 1e-5f)) << name;
      EXPECT_NEAR(std::abs(theirs.sensor_orientation_.dot(pose.orientation)), 1.0f, 1e-4f) << name;
    }
  }
}

TEST(PclInterop, WeReadWhatPclWritesIncludingTheSensorPose) {
  TempDir dir;
  pcl::PointCloud<pcl::PointXYZRGBL> theirs;
  for (int i = 0; i < 200; ++i) {
    pcl::PointXYZRGBL p;
    p.x = 0.01f * i;
    p.y = -0.02f * i;
    p.z = 1.0f + 0.001f * i;
    p.r = static_cast<uint8_t>(i);
    p.g = static_cast<uint8_t>(255 - i);
    p.b = 7;
    p.label = static_cast<uint32_t>(i % 4);
    theirs.push_back(p);
  }
  theirs.sensor_origin_ = Eigen::Vector4f(0.5f, -0.25f, 0.125f, 0.0f);
  theirs.sensor_orientation_ =
      Eigen::Quaternionf(Eigen::AngleAxisf(0.7f, Eigen::Vector3f(0, 1, 1).normalized()));
  for (const char* name : {"pcl_b.pcd", "pcl_a.pcd", "pcl_c.pcd", "pcl_b.ply", "pcl_a.ply"}) {
    const std::string path = dir.file(name);
    const std::string n(name);
    int rc;
    if (n == "pcl_b.pcd")
      rc = pcl::io::savePCDFileBinary(path, theirs);
    else if (n == "pcl_a.pcd")
      rc = pcl::io::savePCDFileASCII(path, theirs);
    else if (n == "pcl_c.pcd")
      rc = pcl::io::savePCDFileBinaryCompressed(path, theirs);
    else if (n == "pcl_b.ply")
      rc = pcl::io::savePLYFileBinary(path, theirs);
    else
      rc = pcl::io::savePLYFileASCII(path, theirs);
    ASSERT_EQ(rc, 0) << name;
    auto r = core::readCloud(path);
    ASSERT_TRUE(r.ok()) << r.error().message();
    const auto& c = r.value().cloud;
    ASSERT_EQ(c.size(), theirs.size()) << name;
    for (std::size_t i = 0; i < c.size(); ++i) {
      const auto& p = theirs[i];
      ASSERT_TRUE(c.positions()[i].isApprox(Eigen::Vector3f(p.x, p.y, p.z), 1e-6f)) << name << i;
      ASSERT_EQ(c.colours()[i], (core::Rgb{p.r, p.g, p.b})) << name << " " << i;
      ASSERT_EQ(c.labels()[i], p.label) << name << " " << i;
    }
    EXPECT_TRUE(c.sensorPose().origin.isApprox(theirs.sensor_origin_.head<3>(), 1e-5f)) << name;
    EXPECT_NEAR(std::abs(c.sensorPose().orientation.dot(theirs.sensor_orientation_)), 1.0f, 1e-4f)
        << name;
  }
}

}  // namespace
