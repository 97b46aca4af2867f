// Guards against region growing across a crease or a colour boundary, into blocked points or
// past its cap, and concurrent grows that disagree with serial ones.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <stdexcept>
#include <thread>
#include <vector>

#include "peduncle/core/label/RegionGrow.h"

using namespace peduncle;

namespace {

// 2 mm spacing; neighbours within 5 mm, normals over 6 mm: every point has plenty of both.
constexpr float kSpacing = 0.002f;
constexpr float kNormalRadius = 0.006f;

core::RegionGrowParams params(float angleDeg = 15.0f, float colourDistance = 40.0f) {
  core::RegionGrowParams p;
  p.maxNormalAngleDeg = angleDeg;
  p.maxColourDistance = colourDistance;
  p.neighbourRadius = 0.005f;
  return p;
}

const core::Rgb kGreen{40, 160, 40};
const core::Rgb kRed{200, 30, 30};

/// A patch of the plane z = 0.4 m facing the sensor: columns x = i * 2 mm for i in [i0, i1],
/// rows y = j * 2 mm for j in [-10, 10]; colour by column.
template <typename ColourOf>
void addFacingPatch(core::LabeledCloud& cloud, int i0, int i1, ColourOf colourOf) {
  for (int i = i0; i <= i1; ++i)
    for (int j = -10; j <= 10; ++j)
      cloud.addPoint({i * kSpacing, j * kSpacing, 0.4f}, colourOf(i));
}

/// A flat 41 x 21 patch; the point in column i (x = i * 2 mm, i in [-20, 20]), row j is at
/// index (i + 20) * 21 + (j + 10).
core::LabeledCloud flatPatch(const core::Rgb& left, const core::Rgb& right) {
  core::LabeledCloud cloud;
  addFacingPatch(cloud, -20, 20, [&](int i) { return i < 0 ? left : right; });
  return cloud;
}
uint32_t flatIndex(int i, int j) {
  return static_cast<uint32_t>((i + 20) * 21 + (j + 10));
}
float xOf(const core::LabeledCloud& c, uint32_t k) {
  return c.positions()[k].x();
}

std::vector<uint32_t> indicesWhere(const core::LabeledCloud& c,
                                   const std::function<bool(uint32_t)>& keep) {
  std::vector<uint32_t> out;
  for (uint32_t k = 0; k < c.size(); ++k)
    if (keep(k))
      out.push_back(k);
  return out;
}

std::vector<uint32_t> allIndices(std::size_t n) {
  std::vector<uint32_t> out(n);
  for (uint32_t k = 0; k < n; ++k)
    out[k] = k;
  return out;
}

TEST(RegionGrow, StopsAtACrease) {
  // Patch A in the plane z = 0.4 (x from -40 mm to 0), patch B in the plane x = 0 going away
  // from the sensor (z from 0.402 to 0.44): one 90-degree crease along x = 0, z = 0.4.
  core::LabeledCloud cloud;
  addFacingPatch(cloud, -20, 0, [](int) { return kGreen; });
  const std::size_t aCount = cloud.size();
  for (int k = 1; k <= 20; ++k)
    for (int j = -10; j <= 10; ++j)
      cloud.addPoint({0.0f, j * kSpacing, 0.4f + k * kSpacing}, kGreen);
  auto onA = [&](uint32_t k) { return k < aCount; };
  auto depth = [&](uint32_t k) { return cloud.positions()[k].z() - 0.4f; };

  core::RegionGrower grower(cloud, kNormalRadius);
  ASSERT_EQ(grower.size(), cloud.size());
  const uint32_t seed = 10;  // x = -40 mm, y = 0
  const auto region = grower.grow(seed, params());
  ASSERT_TRUE(std::binary_search(region.begin(), region.end(), seed));
  ASSERT_TRUE(std::is_sorted(region.begin(), region.end()));

  std::size_t farA = 0, farB = 0, reachedFarA = 0, reachedB = 0, reachedFarB = 0;
  for (uint32_t k = 0; k < cloud.size(); ++k) {
    const bool in = std::binary_search(region.begin(), region.end(), k);
    // "Far": beyond the normal radius from the crease, where normals are those of the plane.
    if (onA(k) && xOf(cloud, k) < -kNormalRadius - 1e-4f) {
      ++farA;
      reachedFarA += in;
    }
    if (!onA(k)) {
      reachedB += in;
      if (depth(k) > kNormalRadius + 1e-4f) {
        ++farB;
        reachedFarB += in;
      }
    }
  }
  EXPECT_EQ(reachedFarA, farA);  // all of patch A away from the crease
  EXPECT_EQ(reachedFarB, 0u) << "grew over the crease";
  EXPECT_LE(reachedB, 21u * 2) << "at most the two rows of B next to the crease";
  EXPECT_LT(region.size(), aCount + 21u * 2);

  // Loosened to 90 degrees, the angle never stops it: it crosses onto all of B.
  const auto loose = grower.grow(seed, params(90.0f));
  EXPECT_EQ(loose, allIndices(cloud.size()));
  // And from a seed on B, the same crease stops it the other way.
  const auto fromB = grower.grow(static_cast<uint32_t>(cloud.size() - 1), params());
  std::size_t fromBFarA = 0, fromBFarB = 0;
  for (uint32_t k : fromB) {
    fromBFarA += onA(k) && xOf(cloud, k) < -kNormalRadius - 1e-4f;
    fromBFarB += !onA(k) && depth(k) > kNormalRadius + 1e-4f;
  }
  EXPECT_EQ(fromBFarA, 0u);
  EXPECT_EQ(fromBFarB, farB);
}

TEST(RegionGrow, StopsAtAColourBoundary) {
  const auto cloud = flatPatch(kGreen, kRed);
  core::RegionGrower grower(cloud, kNormalRadius);
  const auto green = indicesWhere(cloud, [&](uint32_t k) { return xOf(cloud, k) < 0; });
  const auto red = indicesWhere(cloud, [&](uint32_t k) { return xOf(cloud, k) >= 0; });

  EXPECT_EQ(grower.grow(flatIndex(-20, 0), params()), green);
  EXPECT_EQ(grower.grow(flatIndex(20, 5), params()), red);
  // Green to red is about 200 apart: a tolerance above that crosses.
  EXPECT_EQ(grower.grow(flatIndex(-20, 0), params(15.0f, 250.0f)), allIndices(cloud.size()));
}

TEST(RegionGrow, ColourIsComparedWithTheSeedNotTheNeighbour) {
  // A ramp in red, 5 per column: each step is small, but the far end is 200 away from the
  // seed's colour.
  core::LabeledCloud cloud;
  addFacingPatch(cloud, -20, 20, [](int i) {
    return core::Rgb{static_cast<uint8_t>(50 + 5 * (i + 20)), 0, 0};
  });
  core::RegionGrower grower(cloud, kNormalRadius);
  const auto region = grower.grow(flatIndex(-20, 0), params(15.0f, 40.0f));
  // Columns within 40 of the seed's red: -20 .. -12.
  EXPECT_EQ(region,
            indicesWhere(cloud, [&](uint32_t k) { return cloud.colours()[k][0] <= 50 + 40; }));
}

TEST(RegionGrow, BlockedPointsAreNeverEntered) {
  const auto cloud = flatPatch(kGreen, kGreen);
  core::RegionGrower grower(cloud, kNormalRadius);
  // A wall three columns wide (x = 0, 2, 4 mm): wider than the 5 mm neighbour radius.
  std::vector<bool> blocked(cloud.size(), false);
  for (int i = 0; i <= 2; ++i)
    for (int j = -10; j <= 10; ++j)
      blocked[flatIndex(i, j)] = true;
  // And a few single points inside the seed's side.
  blocked[flatIndex(-10, 0)] = blocked[flatIndex(-5, 3)] = true;

  const auto region = grower.grow(flatIndex(-20, 0), params(), &blocked);
  EXPECT_EQ(region,
            indicesWhere(cloud, [&](uint32_t k) { return xOf(cloud, k) < 0 && !blocked[k]; }));
  // Without the mask it covers everything.
  EXPECT_EQ(grower.grow(flatIndex(-20, 0), params()).size(), cloud.size());
  // A blocked seed is not entered either.
  EXPECT_TRUE(grower.grow(flatIndex(1, 0), params(), &blocked).empty());
  // A mask of the wrong size is a programming error.
  const std::vector<bool> tooShort(cloud.size() - 1, false);
  EXPECT_THROW(grower.grow(0, params(), &tooShort), std::invalid_argument);
}

TEST(RegionGrow, MaxPointsIsRespected) {
  const auto cloud = flatPatch(kGreen, kGreen);
  core::RegionGrower grower(cloud, kNormalRadius);
  const uint32_t seed = flatIndex(0, 0);
  const auto full = grower.grow(seed, params());
  ASSERT_EQ(full.size(), cloud.size());
  std::vector<uint32_t> smaller;
  for (std::size_t limit : {1u, 2u, 50u, 300u}) {
    auto p = params();
    p.maxPoints = limit;
    const auto region = grower.grow(seed, p);
    ASSERT_EQ(region.size(), limit);
    EXPECT_TRUE(std::is_sorted(region.begin(), region.end()));
    EXPECT_TRUE(std::binary_search(region.begin(), region.end(), seed));
    // Breadth first: a smaller limit keeps a subset, the points reached first.
    EXPECT_TRUE(std::includes(region.begin(), region.end(), smaller.begin(), smaller.end()));
    smaller = region;
    // Two hops of at most 5 mm reach more than 50 points on this grid.
    if (limit <= 50) {
      for (uint32_t k : region)
        EXPECT_LE((cloud.positions()[k] - cloud.positions()[seed]).norm(), 0.0101f);
    }
  }
  auto p = params();
  p.maxPoints = cloud.size() + 10;
  EXPECT_EQ(grower.grow(seed, p).size(), cloud.size());
}

TEST(RegionGrow, SeedOutOfRangeGivesNothing) {
  const auto cloud = flatPatch(kGreen, kGreen);
  core::RegionGrower grower(cloud, kNormalRadius);
  EXPECT_TRUE(grower.grow(static_cast<uint32_t>(cloud.size()), params()).empty());
  EXPECT_TRUE(grower.grow(std::numeric_limits<uint32_t>::max(), params()).empty());
  // A radius that finds nothing, or a NaN tolerance: the seed alone.
  auto p = params();
  p.neighbourRadius = 0.0f;
  EXPECT_EQ(grower.grow(7, p), std::vector<uint32_t>{7});
  p = params(std::numeric_limits<float>::quiet_NaN());
  EXPECT_EQ(grower.grow(7, p), std::vector<uint32_t>{7});
  // An empty grower, from nothing or from an empty cloud.
  core::RegionGrower none;
  EXPECT_EQ(none.size(), 0u);
  EXPECT_TRUE(none.grow(0, params()).empty());
  core::RegionGrower fromEmpty{core::LabeledCloud()};
  EXPECT_EQ(fromEmpty.size(), 0u);
  EXPECT_TRUE(fromEmpty.grow(0, params()).empty());
}

TEST(RegionGrow, FlippedNormalsDoNotStopGrowthAndUnusableOnesAreSkipped) {
  const auto cloud = flatPatch(kGreen, kGreen);
  std::vector<Eigen::Vector3f> normals(cloud.size());
  for (std::size_t k = 0; k < normals.size(); ++k)
    normals[k] = Eigen::Vector3f(0, 0, k % 2 ? 3.0f : -1.0f);  // flipped and not unit
  const uint32_t hole = flatIndex(5, 5);
  normals[hole] = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
  const uint32_t zero = flatIndex(-5, -5);
  normals[zero] = Eigen::Vector3f::Zero();
  core::RegionGrower grower(cloud, normals);
  EXPECT_FLOAT_EQ(grower.normals()[1].z(), 1.0f);  // normalised

  auto expected = allIndices(cloud.size());
  expected.erase(std::remove_if(expected.begin(), expected.end(),
                                [&](uint32_t k) { return k == hole || k == zero; }),
                 expected.end());
  EXPECT_EQ(grower.grow(flatIndex(-20, 0), params(1.0f)), expected);
  // Seeded on a point without a normal: itself only.
  EXPECT_EQ(grower.grow(hole, params()), std::vector<uint32_t>{hole});

  EXPECT_THROW(core::RegionGrower(cloud, std::vector<Eigen::Vector3f>(3)), std::invalid_argument);
}

TEST(RegionGrow, OutlivesTheCloudAndIgnoresLaterEdits) {
  auto cloud = flatPatch(kGreen, kRed);
  core::RegionGrower grower(cloud, kNormalRadius);
  // The copy is what is tested: it must keep growing on the cloud as it was.
  const core::RegionGrower copy = grower;  // NOLINT(performance-unnecessary-copy-initialization)
  const auto before = grower.grow(flatIndex(-20, 0), params());
  for (auto& c : cloud.colours())
    c = kGreen;
  cloud.labels().assign(cloud.size(), 2);
  EXPECT_EQ(grower.grow(flatIndex(-20, 0), params()), before);
  cloud = core::LabeledCloud();
  EXPECT_EQ(grower.grow(flatIndex(-20, 0), params()), before);
  EXPECT_EQ(copy.grow(flatIndex(-20, 0), params()), before);
}

TEST(RegionGrow, ConcurrentGrowsAgreeWithSerialOnes) {
  const auto cloud = flatPatch(kGreen, kRed);
  const core::RegionGrower grower(cloud, kNormalRadius);
  const std::vector<uint32_t> seeds = {flatIndex(-20, 0), flatIndex(20, 0), flatIndex(-3, 7),
                                       flatIndex(4, -9)};
  std::vector<std::vector<uint32_t>> serial;
  for (uint32_t s : seeds)
    serial.push_back(grower.grow(s, params()));
  std::vector<std::vector<uint32_t>> parallel(seeds.size());
  std::vector<std::thread> threads;
  for (std::size_t t = 0; t < seeds.size(); ++t)
    threads.emplace_back([&, t] {
      for (int repeat = 0; repeat < 20; ++repeat)
        parallel[t] = grower.grow(seeds[t], params());
    });
  for (auto& t : threads)
    t.join();
  EXPECT_EQ(parallel, serial);
}

TEST(RegionGrow, ReportsProgressAndCanBeCancelled) {
  const auto cloud = flatPatch(kGreen, kGreen);
  double last = -1;
  core::Progress progress([&](double fraction, const std::string&) { last = fraction; });
  core::RegionGrower grower(cloud, kNormalRadius, &progress);
  EXPECT_FALSE(grower.cancelled());
  EXPECT_EQ(last, 1.0);
  EXPECT_EQ(grower.size(), cloud.size());

  core::Progress cancelled;
  cancelled.cancel();
  core::RegionGrower stopped(cloud, kNormalRadius, &cancelled);
  EXPECT_TRUE(stopped.cancelled());
  EXPECT_EQ(stopped.size(), 0u);
  EXPECT_TRUE(stopped.grow(0, params()).empty());
}

}  // namespace
