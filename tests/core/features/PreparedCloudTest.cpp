// Guards against a prepared cloud that loses its source map, file path, error kind or remedy,
// or ignores a cancel.
#include "peduncle/core/features/PreparedCloud.h"

#include <gtest/gtest.h>

#include "TestSupport.h"
#include "ToyPepper.h"
#include "peduncle/core/io/CloudIO.h"

using namespace peduncle;
using peduncle::test::TempDir;

namespace {

TEST(PreparedCloud, FromAFileKeepsThePathInfoAndSourceMap) {
  TempDir dir;
  const std::string path = dir.file("toy.ply");
  const auto cloud = test::toyPepper(1);
  ASSERT_TRUE(core::writeCloud(path, cloud).ok());
  auto p = core::prepareCloud(path, core::PreprocessConfig{}, core::FeatureConfig{});
  ASSERT_TRUE(p.ok()) << p.error().message();
  EXPECT_EQ(p.value().path, path);
  EXPECT_EQ(p.value().name, "toy.ply");
  EXPECT_EQ(p.value().sourcePoints, cloud.size());
  EXPECT_EQ(p.value().sourceToOut.size(), cloud.size());
  EXPECT_EQ(p.value().features.rows(), static_cast<Eigen::Index>(p.value().cloud.size()));
  EXPECT_EQ(p.value().features.cols(), core::FeatureConfig{}.dimension());
}

TEST(PreparedCloud, ErrorsNameTheFileAndKeepTheirKind) {
  TempDir dir;
  auto missing =
      core::prepareCloud(dir.file("nope.ply"), core::PreprocessConfig{}, core::FeatureConfig{});
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().kind, core::ErrorKind::Io) << missing.error().message();
  EXPECT_EQ(missing.error().file, dir.file("nope.ply"));

  test::writeBytes(dir.file("bad.ply"), "ply\nformat ascii 1.0\nelement vertex 3\nend_header\n");
  auto damaged =
      core::prepareCloud(dir.file("bad.ply"), core::PreprocessConfig{}, core::FeatureConfig{});
  ASSERT_FALSE(damaged.ok());
  EXPECT_EQ(damaged.error().kind, core::ErrorKind::Format) << damaged.error().message();

  core::PreprocessConfig tooFine;
  tooFine.voxelLeaf = 1e-9;  // far too many cells for the toy's extent
  auto invalid = core::prepareCloud(test::toyPepper(1), "toy", tooFine, core::FeatureConfig{});
  ASSERT_FALSE(invalid.ok());
  EXPECT_EQ(invalid.error().kind, core::ErrorKind::Invalid) << invalid.error().message();
  EXPECT_EQ(invalid.error().file, "toy");
}

TEST(PreparedCloud, AnErrorKeepsItsRemedyWhenItIsWrapped) {
  core::Error foreign("a.ply", "foreign label ids", core::ErrorKind::Format);
  foreign.remedy = core::ErrorRemedy::RemapLabels;
  const auto wrapped = foreign.rephrased("list.txt", "a.ply: " + foreign.reason);
  EXPECT_EQ(wrapped.file, "list.txt");
  EXPECT_EQ(wrapped.kind, core::ErrorKind::Format);
  EXPECT_EQ(wrapped.remedy, core::ErrorRemedy::RemapLabels);

  TempDir dir;
  auto cloud = test::makeCloud(50, false);
  cloud.labels()[2] = 40;
  ASSERT_TRUE(core::writeCloud(dir.file("foreign.pcd"), cloud).ok());
  auto refused =
      core::prepareCloud(dir.file("foreign.pcd"), core::PreprocessConfig{}, core::FeatureConfig{});
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().remedy, core::ErrorRemedy::RemapLabels) << refused.error().message();
  EXPECT_EQ(refused.error().file, dir.file("foreign.pcd"));
}

TEST(PreparedCloud, CancelIsCancelledFromMemoryAndFromAFile) {
  TempDir dir;
  const std::string path = dir.file("toy.ply");
  ASSERT_TRUE(core::writeCloud(path, test::toyPepper(2)).ok());
  core::Progress cancelled;
  cancelled.cancel();
  auto fromMemory = core::prepareCloud(test::toyPepper(2), "toy", core::PreprocessConfig{},
                                       core::FeatureConfig{}, &cancelled);
  ASSERT_FALSE(fromMemory.ok());
  EXPECT_TRUE(fromMemory.error().isCancelled()) << fromMemory.error().message();
  EXPECT_EQ(fromMemory.error().file, "toy");
  auto fromFile =
      core::prepareCloud(path, core::PreprocessConfig{}, core::FeatureConfig{}, &cancelled);
  ASSERT_FALSE(fromFile.ok());
  EXPECT_TRUE(fromFile.error().isCancelled()) << fromFile.error().message();
  EXPECT_EQ(fromFile.error().file, path);
}

}  // namespace
