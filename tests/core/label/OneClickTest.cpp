// One-click fruit and one-click peduncle on synthetic peppers with exact labels: what a
// click labels against the truth.
#include <gtest/gtest.h>

#include <algorithm>

#include "peduncle/core/cloud/LabelSchema.h"
#include "peduncle/core/label/OneClick.h"
#include "peduncle/core/synth/Synth.h"

using namespace peduncle;

namespace {

struct Score {
  double precision = 0, recall = 0;
};

Score score(const core::LabeledCloud& cloud, const std::vector<uint32_t>& picked, uint32_t cls) {
  std::size_t right = 0, total = 0;
  for (uint32_t i : picked)
    right += cloud.labels()[i] == cls;
  for (uint32_t l : cloud.labels())
    total += l == cls;
  return {picked.empty() ? 0.0 : double(right) / double(picked.size()),
          total ? double(right) / double(total) : 0.0};
}

/// The point of class `cls` nearest `p`.
uint32_t nearestOf(const core::LabeledCloud& cloud, const Eigen::Vector3f& p, uint32_t cls) {
  uint32_t best = 0;
  float bestD = 1e9f;
  for (uint32_t i = 0; i < cloud.size(); ++i)
    if (cloud.labels()[i] == cls && (cloud.positions()[i] - p).norm() < bestD) {
      bestD = (cloud.positions()[i] - p).norm();
      best = i;
    }
  return best;
}

core::LabeledCloud pepper(uint64_t seed, core::SynthTruth& truth) {
  core::SynthParams p;
  p.seed = seed;
  return core::generatePepperCloud(p, &truth);
}

}  // namespace

TEST(OneClick, FruitClickLabelsTheVisibleFruitSurface) {
  for (uint64_t seed : {1001u, 1005u, 1009u}) {
    core::SynthTruth truth;
    const auto cloud = pepper(seed, truth);
    // Click where the camera sees the fruit: the fruit point nearest the sensor-facing side.
    const Eigen::Vector3f facing = truth.fruitCentre - Eigen::Vector3f(0, 0, truth.fruitWidth / 2);
    const auto pick = core::pickFruit(cloud, nearestOf(cloud, facing, core::kPepper));
    ASSERT_TRUE(pick.found) << "seed " << seed;
    const Score s = score(cloud, pick.points, core::kPepper);
    EXPECT_GT(s.precision, 0.95) << "seed " << seed;
    EXPECT_GT(s.recall, 0.7) << "seed " << seed;
  }
}

TEST(OneClick, StalkClickGrowsAlongThePeduncleOnly) {
  for (uint64_t seed : {1001u, 1005u, 1009u}) {
    core::SynthTruth truth;
    const auto cloud = pepper(seed, truth);
    ASSERT_GE(truth.stalk.size(), 2u);
    const Eigen::Vector3f middle = truth.stalk[truth.stalk.size() / 2];
    const auto picked = core::pickStalk(cloud, nearestOf(cloud, middle, core::kPeduncle));
    const Score s = score(cloud, picked, core::kPeduncle);
    EXPECT_GT(s.precision, 0.9) << "seed " << seed;
    EXPECT_GT(s.recall, 0.3) << "seed " << seed;
  }
}

TEST(OneClick, OutOfRangeSeedsPickNothing) {
  core::SynthParams p;
  const auto cloud = core::generatePepperCloud(p);
  EXPECT_FALSE(core::pickFruit(cloud, uint32_t(cloud.size())).found);
  EXPECT_TRUE(core::pickStalk(cloud, uint32_t(cloud.size())).empty());
}

TEST(OneClick, AcceptOneClusterTakesTheLinkedPointsOfTheSeedsClassOnly) {
  // Two grids of proposed peduncle points 2 mm apart, 5 cm from each other, a proposed pepper
  // grid touching the first, and an unproposed point among them.
  std::vector<Eigen::Vector3f> positions;
  std::vector<uint32_t> proposal;
  auto grid = [&](const Eigen::Vector3f& at, uint32_t cls) {
    for (int x = 0; x < 10; ++x)
      for (int y = 0; y < 10; ++y) {
        positions.push_back(at + Eigen::Vector3f(0.002f * x, 0.002f * y, 0));
        proposal.push_back(cls);
      }
  };
  grid({0, 0, 1}, core::kPeduncle);          // 0..99
  grid({0.05f, 0, 1}, core::kPeduncle);      // 100..199: a gap of 3 cm
  grid({0.02f, 0, 1}, core::kPepper);        // 200..299: beside the first, 2 mm on
  positions.push_back({0.001f, 0.001f, 1});  // 300: no proposal, inside the first
  proposal.push_back(0);
  const auto first = core::proposalCluster(positions, proposal, 55);
  ASSERT_EQ(first.size(), 100u);
  EXPECT_EQ(first.front(), 0u);
  EXPECT_EQ(first.back(), 99u);
  const auto second = core::proposalCluster(positions, proposal, 150);
  ASSERT_EQ(second.size(), 100u);
  EXPECT_EQ(second.front(), 100u);
  const auto fruit = core::proposalCluster(positions, proposal, 250);
  ASSERT_EQ(fruit.size(), 100u);
  EXPECT_EQ(fruit.front(), 200u);
  EXPECT_TRUE(core::proposalCluster(positions, proposal, 300).empty());
  EXPECT_TRUE(core::proposalCluster(positions, proposal, 301).empty());
  // A tolerance past the gap joins the two stalk grids.
  EXPECT_EQ(core::proposalCluster(positions, proposal, 55, 0.04f).size(), 200u);
}
