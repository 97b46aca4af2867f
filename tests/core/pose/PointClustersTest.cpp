// Guards the grid Euclidean clustering that groups fruit points into peppers against a cluster
// split at a cell border, two clusters merged through a cell they only share diagonally, and
// lost or repeated points: its clusters must equal those of region growing over PCL's kd-tree
// (one radius search per point) on the same points. And the neighbour graph the peduncle's
// region growing and geodesics walk: every pair within the tolerance, no other, by brute force;
// and the points within reach of each fruit's top, by brute force too.

#include <gtest/gtest.h>

#include <algorithm>

#include "PointClusters.h"
#include "peduncle/core/base/Random.h"

namespace peduncle {
namespace {

using Vec3 = Eigen::Vector3f;

/// Blobs, chains of points a little closer or farther apart than the tolerance, and a sprinkle
/// of isolated points, around `offset`.
std::vector<Vec3> mixedPoints(uint64_t seed, const Vec3& offset) {
  core::Random rng(seed);
  std::vector<Vec3> pts;
  for (int blob = 0; blob < 12; ++blob) {
    const Vec3 c(static_cast<float>(rng.uniform(-0.3, 0.3)),
                 static_cast<float>(rng.uniform(-0.3, 0.3)),
                 static_cast<float>(rng.uniform(0.4, 0.9)));
    const int n = static_cast<int>(rng.integer(20, 400));
    const double r = rng.uniform(0.005, 0.04);
    for (int i = 0; i < n; ++i)
      pts.push_back(offset + c +
                    Vec3(static_cast<float>(rng.uniform(-r, r)),
                         static_cast<float>(rng.uniform(-r, r)),
                         static_cast<float>(rng.uniform(-r, r))));
  }
  for (int chain = 0; chain < 8; ++chain) {
    Vec3 p(static_cast<float>(rng.uniform(-0.3, 0.3)), static_cast<float>(rng.uniform(-0.3, 0.3)),
           static_cast<float>(rng.uniform(0.4, 0.9)));
    const Vec3 dir =
        Vec3(static_cast<float>(rng.uniform(-1, 1)), static_cast<float>(rng.uniform(-1, 1)),
             static_cast<float>(rng.uniform(-1, 1)))
            .normalized();
    const float step = static_cast<float>(rng.uniform(0.0055, 0.0065));  // around 6 mm
    for (int i = 0; i < 30; ++i) {
      pts.push_back(offset + p);
      p += step * dir;
    }
  }
  for (int i = 0; i < 300; ++i)
    pts.push_back(offset + Vec3(static_cast<float>(rng.uniform(-0.4, 0.4)),
                                static_cast<float>(rng.uniform(-0.4, 0.4)),
                                static_cast<float>(rng.uniform(0.3, 1.0))));
  return pts;
}

std::vector<uint32_t> everyOther(std::size_t n) {
  std::vector<uint32_t> idx;
  for (uint32_t i = 0; i < n; i += 2)
    idx.push_back(i);
  return idx;
}

TEST(PointClusters, EqualRegionGrowingOverAKdTree) {
  for (uint64_t seed : {1u, 2u, 3u}) {
    const auto pts = mixedPoints(seed, Vec3::Zero());
    std::vector<uint32_t> all(pts.size());
    for (uint32_t i = 0; i < pts.size(); ++i)
      all[i] = i;
    for (float tol : {0.002f, 0.006f, 0.02f})
      for (std::size_t minSize : {std::size_t{1}, std::size_t{25}}) {
        SCOPED_TRACE(testing::Message()
                     << "seed " << seed << " tolerance " << tol << " min " << minSize);
        const auto grid = core::euclideanClusters(pts, all, tol, minSize);
        const auto tree = core::euclideanClustersKdTree(pts, all, tol, minSize);
        EXPECT_EQ(grid, tree);
        if (minSize == 1) {  // some points are linked, not all
          EXPECT_LT(grid.size(), pts.size());
          EXPECT_GT(grid.size(), 1u);
        }
        if (minSize == 1) {  // every point in exactly one cluster
          std::size_t total = 0;
          for (const auto& c : grid)
            total += c.size();
          EXPECT_EQ(total, pts.size());
        }
      }
    // A subset of the points, as the fruit points are of a cloud.
    EXPECT_EQ(core::euclideanClusters(pts, everyOther(pts.size()), 0.006f, 5),
              core::euclideanClustersKdTree(pts, everyOther(pts.size()), 0.006f, 5));
  }
}

TEST(PointClusters, ByFirstPointOrderHoldsTheSameClustersInTheOrderOfTheirLowestIndex) {
  const auto pts = mixedPoints(9, Vec3::Zero());
  std::vector<uint32_t> all(pts.size());
  for (uint32_t i = 0; i < pts.size(); ++i)
    all[i] = i;
  auto expected = core::euclideanClustersKdTree(pts, all, 0.006f, 3);
  ASSERT_GT(expected.size(), 5u);
  std::sort(expected.begin(), expected.end(),
            [](const auto& a, const auto& b) { return a.front() < b.front(); });
  EXPECT_EQ(core::euclideanClusters(pts, all, 0.006f, 3, core::ClusterOrder::ByFirstPoint),
            expected);
  // Indices in any order: the same.
  std::vector<uint32_t> reversed(all.rbegin(), all.rend());
  EXPECT_EQ(core::euclideanClusters(pts, reversed, 0.006f, 3, core::ClusterOrder::ByFirstPoint),
            expected);
  // Past the grid's range (the kd-tree fallback): in that order too.
  auto wide = pts;
  wide.push_back(Vec3(20000, 0, 0));
  std::vector<uint32_t> wideAll(wide.size());
  for (uint32_t i = 0; i < wide.size(); ++i)
    wideAll[i] = i;
  EXPECT_EQ(core::euclideanClusters(wide, wideAll, 0.006f, 3, core::ClusterOrder::ByFirstPoint),
            expected);
}

TEST(PointClusters, ChainsJustUnderTheToleranceStayWholeAndJustOverFallApart) {
  std::vector<Vec3> pts;
  for (int i = 0; i < 50; ++i)  // 5.9 mm steps along a diagonal: one cluster at 6 mm
    pts.push_back(Vec3(1, 1, 1).normalized() * (0.0059f * static_cast<float>(i)));
  for (int i = 0; i < 50; ++i)  // 6.1 mm steps: fifty clusters
    pts.push_back(Vec3(0.5f, 0, 0) + Vec3(0, 1, 0) * (0.0061f * static_cast<float>(i)));
  std::vector<uint32_t> all(pts.size());
  for (uint32_t i = 0; i < pts.size(); ++i)
    all[i] = i;
  const auto clusters = core::euclideanClusters(pts, all, 0.006f, 1);
  ASSERT_EQ(clusters.size(), 51u);
  EXPECT_EQ(clusters[0].size(), 50u);
  EXPECT_EQ(clusters[0].front(), 0u);
  EXPECT_EQ(clusters[1].size(), 1u);
}

TEST(PointClusters, FarApartPointsAndEmptyInput) {
  // Kilometres apart (past the grid's cell range): the kd-tree fallback, same answer.
  auto pts = mixedPoints(7, Vec3::Zero());
  const auto far = mixedPoints(8, Vec3(20000, 0, 0));
  pts.insert(pts.end(), far.begin(), far.end());
  std::vector<uint32_t> all(pts.size());
  for (uint32_t i = 0; i < pts.size(); ++i)
    all[i] = i;
  EXPECT_EQ(core::euclideanClusters(pts, all, 0.006f, 10),
            core::euclideanClustersKdTree(pts, all, 0.006f, 10));
  EXPECT_TRUE(core::euclideanClusters(pts, {}, 0.006f, 1).empty());
  EXPECT_TRUE(core::euclideanClusters(pts, {0, 1}, 0.006f, 3).empty());
  EXPECT_TRUE(core::euclideanClusters(pts, all, 0.0f, 1).empty());
}

/// Every pair of `indices` positions within `tol`, by brute force, as sorted adjacency lists.
std::vector<std::vector<uint32_t>> bruteNeighbours(const std::vector<Vec3>& pts,
                                                   const std::vector<uint32_t>& indices,
                                                   float tol) {
  std::vector<std::vector<uint32_t>> out(indices.size());
  for (uint32_t k = 0; k < indices.size(); ++k)
    for (uint32_t m = 0; m < indices.size(); ++m)
      if (m != k && (pts[indices[m]] - pts[indices[k]]).norm() < tol)
        out[k].push_back(m);
  return out;
}

/// Checks the graph against brute force, leaving out pairs within 1e-6 of the tolerance (which
/// side of it they fall on depends on how the distance is rounded).
void expectGraphEqualsBruteForce(const std::vector<Vec3>& pts, const std::vector<uint32_t>& indices,
                                 float tol) {
  const auto g = core::neighbourGraph(pts, indices, tol);
  const auto brute = bruteNeighbours(pts, indices, tol + 1e-6f);
  ASSERT_EQ(g.start.size(), indices.size() + 1);
  ASSERT_EQ(g.next.size(), g.length.size());
  std::size_t edges = 0;
  for (uint32_t k = 0; k < indices.size(); ++k) {
    std::vector<uint32_t> mine(g.next.begin() + g.start[k], g.next.begin() + g.start[k + 1]);
    std::sort(mine.begin(), mine.end());
    ASSERT_EQ(std::adjacent_find(mine.begin(), mine.end()), mine.end()) << "a pair twice";
    std::vector<uint32_t> sure;
    for (uint32_t m : brute[k])
      if ((pts[indices[m]] - pts[indices[k]]).norm() < tol - 1e-6f)
        sure.push_back(m);
    // Everything surely inside is there; nothing outside the tolerance (plus rounding) is.
    EXPECT_TRUE(std::includes(mine.begin(), mine.end(), sure.begin(), sure.end())) << "point " << k;
    EXPECT_TRUE(std::includes(brute[k].begin(), brute[k].end(), mine.begin(), mine.end()))
        << "point " << k;
    for (uint32_t e = g.start[k]; e < g.start[k + 1]; ++e)
      EXPECT_NEAR(g.length[e], (pts[indices[g.next[e]]] - pts[indices[k]]).norm(), 1e-7f);
    edges += mine.size();
  }
  EXPECT_GT(edges, 0u);
  EXPECT_LT(edges, indices.size() * (indices.size() - 1));
}

TEST(PointClusters, NeighbourGraphHoldsEveryPairWithinTheToleranceAndNoOther) {
  const auto pts = mixedPoints(4, Vec3::Zero());
  std::vector<uint32_t> all(pts.size());
  for (uint32_t i = 0; i < pts.size(); ++i)
    all[i] = i;
  for (float tol : {0.003f, 0.006f, 0.02f}) {
    SCOPED_TRACE(testing::Message() << "tolerance " << tol);
    expectGraphEqualsBruteForce(pts, all, tol);
    expectGraphEqualsBruteForce(pts, everyOther(pts.size()), tol);
  }
  // Kilometres apart: the kd-tree fallback, same pairs.
  auto wide = mixedPoints(5, Vec3::Zero());
  const auto far = mixedPoints(6, Vec3(20000, 0, 0));
  wide.insert(wide.end(), far.begin(), far.end());
  expectGraphEqualsBruteForce(wide, everyOther(wide.size()), 0.006f);
  EXPECT_EQ(core::neighbourGraph(pts, {}, 0.006f).start.size(), 1u);
  EXPECT_TRUE(core::neighbourGraph(pts, {0, 1}, 0.0f).next.empty());
}

/// Checks PointsNear over `subset` of `pts` against brute force for each query and radius.
void expectWithinEqualsBruteForce(const std::vector<Vec3>& pts, const std::vector<uint32_t>& subset,
                                  const std::vector<Vec3>& queries) {
  for (float radius : {0.004f, 0.03f, 0.09f}) {
    SCOPED_TRACE(testing::Message() << "radius " << radius);
    const core::PointsNear near(pts, subset, radius);
    std::vector<std::vector<uint32_t>> got;
    for (const auto& q : queries)
      got.push_back(near.within(q));
    std::size_t found = 0;
    for (std::size_t q = 0; q < queries.size(); ++q) {
      std::vector<uint32_t> sure, maybe;
      for (uint32_t k = 0; k < subset.size(); ++k) {
        const float d = (pts[subset[k]] - queries[q]).norm();
        if (d < radius - 1e-6f)
          sure.push_back(k);
        if (d < radius + 1e-6f)
          maybe.push_back(k);
      }
      EXPECT_TRUE(std::is_sorted(got[q].begin(), got[q].end()));
      EXPECT_TRUE(std::includes(got[q].begin(), got[q].end(), sure.begin(), sure.end()))
          << "query " << q;
      EXPECT_TRUE(std::includes(maybe.begin(), maybe.end(), got[q].begin(), got[q].end()))
          << "query " << q;
      found += got[q].size();
    }
    EXPECT_GT(found, queries.size());
  }
}

TEST(PointClusters, PointsWithinARadiusAreThoseOfBruteForce) {
  auto pts = mixedPoints(7, Vec3::Zero());
  const auto subset = everyOther(pts.size());
  // Queries among the points, between them, and far outside the grid on every side.
  std::vector<Vec3> queries;
  for (std::size_t i = 0; i < pts.size(); i += 97)
    queries.push_back(pts[i] + Vec3(0.003f, -0.002f, 0.001f));
  for (const Vec3& far : {Vec3(5, 0, 0), Vec3(-5, 0, 0), Vec3(0, 0, -3), Vec3(0.1f, 0.1f, 2.0f)})
    queries.push_back(far);
  expectWithinEqualsBruteForce(pts, subset, queries);
  // Kilometres apart (past the grid's cell range): the kd-tree fallback, same answers.
  {
    SCOPED_TRACE("kd-tree fallback");
    auto wide = pts;
    const auto far = mixedPoints(8, Vec3(20000, 0, 0));
    wide.insert(wide.end(), far.begin(), far.end());
    auto farQueries = queries;
    farQueries.push_back(far[3] + Vec3(0.002f, 0, 0));
    expectWithinEqualsBruteForce(wide, everyOther(wide.size()), farQueries);
  }
  const std::vector<uint32_t> none;
  EXPECT_TRUE(core::PointsNear(pts, none, 0.01f).within(queries[0]).empty());
}

}  // namespace
}  // namespace peduncle
