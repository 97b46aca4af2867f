// Guards against a voxel grid with the wrong majority label or mean colour, nondeterministic
// output, an outlier filter that keeps far points or other points than PCL's, and bad --sor
// values accepted.
#include <gtest/gtest.h>
#include <pcl/filters/statistical_outlier_removal.h>

#include <random>

#include "TestSupport.h"
#include "peduncle/core/cloud/LabelSchema.h"
#include "peduncle/core/features/Preprocess.h"
#include "peduncle/core/io/CloudIO.h"

using namespace peduncle;

namespace {

TEST(VoxelGrid, MajorityLabelAndMeanColourPerVoxel) {
  core::LabeledCloud c;
  // Voxel A (leaf 1): 2 pepper, 1 peduncle -> pepper. Colours average to (20, 40, 60).
  c.addPoint({0.1f, 0.1f, 0.1f}, {10, 20, 30}, core::kPepper);
  c.addPoint({0.2f, 0.1f, 0.1f}, {20, 40, 60}, core::kPepper);
  c.addPoint({0.3f, 0.1f, 0.1f}, {30, 60, 90}, core::kPeduncle);
  // Voxel B: 1 peduncle, 1 pepper -> tie -> peduncle.
  c.addPoint({1.5f, 0.1f, 0.1f}, {0, 0, 0}, core::kPeduncle);
  c.addPoint({1.6f, 0.1f, 0.1f}, {0, 0, 0}, core::kPepper);
  // Voxel C: other vs unlabelled tie -> other; pepper vs other tie elsewhere -> pepper.
  c.addPoint({0.1f, 1.5f, 0.1f}, {0, 0, 0}, core::kUnlabelled);
  c.addPoint({0.2f, 1.5f, 0.1f}, {0, 0, 0}, core::kOtherPlant);
  c.addPoint({0.1f, 0.1f, 1.5f}, {0, 0, 0}, core::kOtherPlant);
  c.addPoint({0.2f, 0.1f, 1.5f}, {0, 0, 0}, core::kPepper);
  // Voxel E: 2 unlabelled beat 1 peduncle (a majority, not a tie).
  c.addPoint({1.5f, 1.5f, 1.5f}, {0, 0, 0}, core::kUnlabelled);
  c.addPoint({1.6f, 1.5f, 1.5f}, {0, 0, 0}, core::kUnlabelled);
  c.addPoint({1.7f, 1.5f, 1.5f}, {0, 0, 0}, core::kPeduncle);
  auto r = core::voxelGrid(c, 1.0);
  ASSERT_TRUE(r.ok());
  const auto& out = r.value().cloud;
  ASSERT_EQ(out.size(), 5u);
  auto labelAt = [&](const Eigen::Vector3f& near) {
    for (std::size_t i = 0; i < out.size(); ++i)
      if ((out.positions()[i] - near).norm() < 0.3f)
        return out.labels()[i];
    return 99u;
  };
  EXPECT_EQ(labelAt({0.2f, 0.1f, 0.1f}), core::kPepper);
  EXPECT_EQ(labelAt({1.55f, 0.1f, 0.1f}), core::kPeduncle);
  EXPECT_EQ(labelAt({0.15f, 1.5f, 0.1f}), core::kOtherPlant);
  EXPECT_EQ(labelAt({0.15f, 0.1f, 1.5f}), core::kPepper);
  EXPECT_EQ(labelAt({1.6f, 1.5f, 1.5f}), core::kUnlabelled);
  // Centroid and mean colour of voxel A.
  bool sawA = false;
  for (std::size_t i = 0; i < out.size(); ++i) {
    if ((out.positions()[i] - Eigen::Vector3f(0.2f, 0.1f, 0.1f)).norm() < 1e-5f) {
      EXPECT_EQ(out.colours()[i], (core::Rgb{20, 40, 60}));
      sawA = true;
    }
  }
  EXPECT_TRUE(sawA);
  // Every input point maps to the voxel holding it.
  for (std::size_t i = 0; i < c.size(); ++i) {
    const int32_t v = r.value().sourceToOut[i];
    ASSERT_GE(v, 0);
    EXPECT_LT((out.positions()[static_cast<std::size_t>(v)] - c.positions()[i]).norm(), 1.0f);
  }
}

TEST(VoxelGrid, IsDeterministicAndZeroLeafKeepsEverything) {
  auto c = test::makeCloud(5000, false);
  auto a = core::voxelGrid(c, 0.05).value();
  auto b = core::voxelGrid(c, 0.05).value();
  EXPECT_TRUE(test::cloudsEqual(a.cloud, b.cloud));
  EXPECT_LT(a.cloud.size(), c.size());
  auto all = core::voxelGrid(c, 0.0).value();
  EXPECT_TRUE(test::cloudsEqual(all.cloud, c));
}

TEST(Preprocess, StatisticalOutlierRemovalDropsFarPoints) {
  std::mt19937 rng(1);
  std::normal_distribution<float> g(0.0f, 0.01f);
  core::LabeledCloud c;
  for (int i = 0; i < 2000; ++i)
    c.addPoint({g(rng), g(rng), 0.5f + g(rng)}, {1, 2, 3}, 1);
  c.addPoint({0.5f, 0.5f, 1.5f}, {1, 2, 3}, 2);  // far outliers
  c.addPoint({-0.4f, 0.3f, 0.9f}, {1, 2, 3}, 2);
  core::PreprocessConfig cfg;
  cfg.voxelLeaf = 0;
  auto r = core::preprocess(c, cfg);
  ASSERT_TRUE(r.ok()) << r.error().message();
  EXPECT_EQ(r.value().sourceToOut[2000], -1);
  EXPECT_EQ(r.value().sourceToOut[2001], -1);
  EXPECT_GE(r.value().outliersRemoved, 2u);
  for (uint32_t l : r.value().cloud.labels())
    EXPECT_EQ(l, 1u);
  cfg.sorEnabled = false;
  EXPECT_EQ(core::preprocess(c, cfg).value().cloud.size(), c.size());
}

// The outlier filter runs its neighbour searches in parallel; it must keep exactly the points
// pcl::StatisticalOutlierRemoval keeps, on a real 640x480 capture (241,407 points).
TEST(Preprocess, StatisticalOutlierRemovalKeepsExactlyPclsPoints) {
  auto loaded = core::readCloud(test::dataFile("milk_cartoon_all_small_clorox.pcd"));
  ASSERT_TRUE(loaded.ok()) << loaded.error().message();
  const auto& cloud = loaded.value().cloud;
  for (const auto& [k, mul] : {std::pair{50, 1.0}, std::pair{8, 0.5}}) {
    auto xyz = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    for (const auto& p : cloud.positions())
      xyz->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
    pcl::StatisticalOutlierRemoval<pcl::PointXYZ> sor;
    sor.setInputCloud(xyz);
    sor.setMeanK(k);
    sor.setStddevMulThresh(mul);
    pcl::Indices keep;
    sor.filter(keep);
    std::vector<uint8_t> kept(cloud.size(), 0);
    for (auto i : keep)
      kept[static_cast<std::size_t>(i)] = 1;
    core::PreprocessConfig cfg;
    cfg.sorMeanK = k;
    cfg.sorStddevMul = mul;
    cfg.voxelLeaf = 0;
    auto r = core::preprocess(cloud, cfg);
    ASSERT_TRUE(r.ok()) << r.error().message();
    ASSERT_EQ(r.value().cloud.size(), keep.size()) << k << ":" << mul;
    std::size_t different = 0;
    for (std::size_t i = 0; i < cloud.size(); ++i)
      different += (r.value().sourceToOut[i] >= 0) != (kept[i] == 1);
    EXPECT_EQ(different, 0u) << k << ":" << mul;
    EXPECT_GT(cloud.size() - keep.size(), 1000u) << "the filter should remove something";
  }
}

TEST(Preprocess, ParsesSorOption) {
  core::PreprocessConfig cfg;
  ASSERT_TRUE(core::parseSorOption("30:2.5", cfg).ok());
  EXPECT_EQ(cfg.sorMeanK, 30);
  EXPECT_DOUBLE_EQ(cfg.sorStddevMul, 2.5);
  ASSERT_TRUE(core::parseSorOption("off", cfg).ok());
  EXPECT_FALSE(cfg.sorEnabled);
  EXPECT_FALSE(core::parseSorOption("30", cfg).ok());
  EXPECT_FALSE(core::parseSorOption("a:b", cfg).ok());
  EXPECT_FALSE(core::parseSorOption("1:1", cfg).ok());
}

TEST(Preprocess, BadSorValuesAreInvalidAndNameTheValueNotAFlag) {
  core::PreprocessConfig cfg;
  for (const char* bad : {"30", "a:b", "1:1", "50:-1", ""}) {
    const auto st = core::parseSorOption(bad, cfg);
    ASSERT_FALSE(st.ok()) << bad;
    EXPECT_EQ(st.error().kind, core::ErrorKind::Invalid) << bad;
    EXPECT_EQ(st.error().reason.find("--"), std::string::npos) << st.error().reason;
    EXPECT_NE(st.error().reason.find(std::string("'") + bad + "'"), std::string::npos)
        << st.error().reason;
  }
  EXPECT_NE(core::parseSorOption("x", cfg).error().reason.find("expected K:STD"),
            std::string::npos);
}

TEST(Preprocess, CancelIsCancelled) {
  core::Progress cancelled;
  cancelled.cancel();
  auto r = core::preprocess(test::makeCloud(2000, false), core::PreprocessConfig{}, &cancelled);
  ASSERT_FALSE(r.ok());
  EXPECT_TRUE(r.error().isCancelled()) << r.error().message();
}

}  // namespace
