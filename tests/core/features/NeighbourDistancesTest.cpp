// Guards against an outlier filter whose k nearest neighbours, or the mean of their distances,
// differ from PCL's by as much as a bit: the k-d tree of our own against PCL's (FLANN) on a
// real capture, on clouds full of exact ties and coincident points, and with points that are
// not finite.
#include <gtest/gtest.h>
#include <pcl/search/kdtree.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <random>

#include "TestSupport.h"
#include "features/NeighbourDistances.h"
#include "features/PointTree.h"
#include "peduncle/core/io/CloudIO.h"

using namespace peduncle;

namespace {

/// The mean distance to the k nearest others as PCL 1.13's StatisticalOutlierRemoval computes
/// it over its k-d tree; NaN where it has none (a point that is not finite).
std::vector<float> pclMeans(const std::vector<Eigen::Vector3f>& points, int k) {
  auto xyz = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  std::vector<std::size_t> index;
  for (std::size_t i = 0; i < points.size(); ++i)
    if (points[i].allFinite()) {
      xyz->push_back(pcl::PointXYZ(points[i].x(), points[i].y(), points[i].z()));
      index.push_back(i);
    }
  pcl::search::KdTree<pcl::PointXYZ> tree(false);
  tree.setInputCloud(xyz);
  std::vector<float> out(points.size(), std::numeric_limits<float>::quiet_NaN());
  pcl::Indices found;
  std::vector<float> squared;
  for (std::size_t j = 0; j < xyz->size(); ++j) {
    tree.nearestKSearch(static_cast<pcl::index_t>(j), k + 1, found, squared);
    double sum = 0;
    for (int m = 1; m <= k; ++m)
      sum += std::sqrt(double(squared[static_cast<std::size_t>(m)]));
    out[index[j]] = static_cast<float>(sum / k);
  }
  return out;
}

/// How many finite points get a mean other than PCL's, bit for bit.
std::size_t bitDifferences(const std::vector<Eigen::Vector3f>& points, int k) {
  std::vector<uint8_t> valid;
  const auto ours = core::detail::meanNeighbourDistances(points, k, valid);
  const auto theirs = pclMeans(points, k);
  std::size_t different = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) {
      EXPECT_EQ(valid[i], 0) << i;
      EXPECT_EQ(ours[i], 0.0f) << i;
      continue;
    }
    EXPECT_EQ(valid[i], 1) << i;
    different += std::memcmp(&ours[i], &theirs[i], sizeof(float)) != 0;
  }
  return different;
}

TEST(NeighbourDistances, EqualPclsToTheBitOnARealCapture) {
  auto loaded = core::readCloud(test::dataFile("milk_cartoon_all_small_clorox.pcd"));
  ASSERT_TRUE(loaded.ok()) << loaded.error().message();
  const auto& points = loaded.value().cloud.positions();
  ASSERT_GT(points.size(), 200000u);
  for (int k : {50, 8, 1})
    EXPECT_EQ(bitDifferences(points, k), 0u) << "k " << k;
}

TEST(NeighbourDistances, EqualPclsWithTiesCoincidentPointsAndNaNs) {
  std::vector<Eigen::Vector3f> points;
  // A lattice: every point has many neighbours at exactly the same distance.
  for (int x = 0; x < 20; ++x)
    for (int y = 0; y < 20; ++y)
      for (int z = 0; z < 3; ++z)
        points.emplace_back(0.01f * x, 0.01f * y, 0.01f * z);
  // 300 copies of one point, more than k, and a few of another.
  for (int i = 0; i < 300; ++i)
    points.emplace_back(0.05f, 0.05f, 0.01f);
  for (int i = 0; i < 7; ++i)
    points.emplace_back(0.5f, 0.5f, 0.5f);
  // Noise far and near, and points that are not finite.
  std::mt19937 rng(3);
  std::normal_distribution<float> g(0.1f, 0.2f);
  for (int i = 0; i < 500; ++i)
    points.emplace_back(g(rng), g(rng), g(rng));
  const float nan = std::numeric_limits<float>::quiet_NaN();
  points.emplace_back(nan, 0.0f, 0.0f);
  points.emplace_back(0.0f, std::numeric_limits<float>::infinity(), 0.0f);
  std::shuffle(points.begin(), points.end(), rng);
  for (int k : {50, 10, 2})
    EXPECT_EQ(bitDifferences(points, k), 0u) << "k " << k;
}

// The radius search the features share: the same lists as PCL's sorted k-d tree search, in the
// same (distance, index) order, on a lattice whose radii are exactly lattice distances (points
// on the sphere's surface and on every split plane) and on the real capture.
TEST(PointTree, RadiusSearchGivesPclsSortedLists) {
  std::vector<Eigen::Vector3f> lattice;
  for (int x = 0; x < 24; ++x)
    for (int y = 0; y < 24; ++y)
      for (int z = 0; z < 4; ++z)
        lattice.emplace_back(0.005f * x, 0.005f * y, 0.005f * z);
  auto loaded = core::readCloud(test::dataFile("milk_cartoon_all_small_clorox.pcd"));
  ASSERT_TRUE(loaded.ok()) << loaded.error().message();
  std::vector<Eigen::Vector3f> capture;
  for (std::size_t i = 0; i < loaded.value().cloud.size(); i += 7)
    capture.push_back(loaded.value().cloud.positions()[i]);
  for (const auto& [points, radius] :
       {std::pair{&lattice, 0.01}, std::pair{&lattice, 0.015}, std::pair{&capture, 0.01}}) {
    std::vector<uint32_t> all(points->size());
    std::iota(all.begin(), all.end(), 0u);
    const core::detail::PointTree tree(*points, all);
    auto xyz = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    for (const auto& p : *points)
      xyz->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
    pcl::search::KdTree<pcl::PointXYZ> pclTree(true);
    pclTree.setInputCloud(xyz);
    std::vector<std::pair<float, uint32_t>> found;
    std::vector<std::pair<uint32_t, float>> stack;
    pcl::Indices indices;
    std::vector<float> squared;
    std::size_t different = 0, total = 0;
    for (std::size_t i = 0; i < points->size(); ++i) {
      const auto& p = (*points)[i];
      tree.within(p.x(), p.y(), p.z(), static_cast<float>(radius * radius), found, stack);
      pclTree.radiusSearch(static_cast<pcl::index_t>(i), radius, indices, squared);
      bool same = found.size() == indices.size();
      for (std::size_t k = 0; same && k < found.size(); ++k)
        same = found[k].second == uint32_t(indices[k]) &&
               std::memcmp(&found[k].first, &squared[k], sizeof(float)) == 0;
      different += !same;
      total += found.size();
    }
    EXPECT_EQ(different, 0u) << points->size() << " points, radius " << radius;
    EXPECT_GT(total, points->size() * 5) << "the radius should hold neighbours";
  }
}

TEST(NeighbourDistances, NoMeansWhenFewerThanKOtherPoints) {
  std::vector<Eigen::Vector3f> points{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  std::vector<uint8_t> valid;
  const auto means = core::detail::meanNeighbourDistances(points, 3, valid);
  EXPECT_EQ(means, std::vector<float>(3, 0.0f));
  EXPECT_EQ(valid, std::vector<uint8_t>(3, 0));
  const auto two = core::detail::meanNeighbourDistances(points, 2, valid);
  EXPECT_EQ(valid, std::vector<uint8_t>(3, 1));
  EXPECT_FLOAT_EQ(two[0], 1.0f);
  EXPECT_FLOAT_EQ(two[1], float((1.0 + std::sqrt(2.0)) / 2));
}

}  // namespace
