// One-click fruit and one-click peduncle on synthetic peppers with exact labels: what a
// click labels against the truth.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>

#include "peduncle/core/cloud/LabelSchema.h"
#include "peduncle/core/io/TruthFile.h"
#include "peduncle/core/label/OneClick.h"
#include "peduncle/core/synth/Synth.h"
#include "peduncle/core/synth/SynthDataset.h"

using namespace peduncle;

namespace {

struct Score {
  double precision = 0, recall = 0, iou = 0;
};

Score score(const std::vector<uint32_t>& truth, const std::vector<uint32_t>& picked, uint32_t cls) {
  std::size_t right = 0, total = 0;
  for (uint32_t i : picked)
    right += truth[i] == cls;
  for (uint32_t l : truth)
    total += l == cls;
  const std::size_t either = total + picked.size() - right;
  return {picked.empty() ? 0.0 : double(right) / double(picked.size()),
          total ? double(right) / double(total) : 0.0,
          either ? double(right) / double(either) : 0.0};
}

/// The point of class `cls` nearest `p`.
uint32_t nearestOf(const std::vector<Eigen::Vector3f>& positions,
                   const std::vector<uint32_t>& truth, const Eigen::Vector3f& p, uint32_t cls) {
  uint32_t best = 0;
  float bestD = 1e9f;
  for (uint32_t i = 0; i < positions.size(); ++i)
    if (truth[i] == cls && (positions[i] - p).norm() < bestD) {
      bestD = (positions[i] - p).norm();
      best = i;
    }
  return best;
}

/// A synthetic pepper with its labels taken away (what the user opens); `truth` keeps them.
core::LabeledCloud unlabelledPepper(const core::SynthParams& p, std::vector<uint32_t>& truth,
                                    core::SynthTruth* geometry = nullptr) {
  core::LabeledCloud cloud =
      geometry ? core::generatePepperCloud(p, geometry) : core::generateCloud(p);
  truth = cloud.labels();
  std::fill(cloud.labels().begin(), cloud.labels().end(), core::kUnlabelled);
  return cloud;
}

/// Labels the points of class `cls` in `truth` as the user's strokes would.
void paint(core::LabeledCloud& cloud, const std::vector<uint32_t>& truth, uint32_t cls) {
  for (std::size_t i = 0; i < truth.size(); ++i)
    if (truth[i] == cls)
      cloud.labels()[i] = cls;
}

/// The paper preset's 50-50 test clouds, in the split's order.
const std::vector<core::SynthCloudSpec>& paperTestClouds() {
  static const std::vector<core::SynthCloudSpec> clouds = [] {
    const auto spec = core::paperPreset();
    std::vector<core::SynthCloudSpec> out;
    for (const auto& id : spec.splits.at("50-50").test)
      for (const auto& c : spec.clouds)
        if (c.id == id)
          out.push_back(c);
    return out;
  }();
  return clouds;
}

core::SynthParams pepperParams(uint64_t seed) {
  core::SynthParams p;
  p.seed = seed;
  return p;
}

}  // namespace

TEST(OneClick, FruitClickLabelsTheVisibleFruitSurface) {
  for (uint64_t seed : {1001u, 1005u, 1009u}) {
    core::SynthTruth geometry;
    std::vector<uint32_t> truth;
    const auto cloud = unlabelledPepper(pepperParams(seed), truth, &geometry);
    // Click where the camera sees the fruit: the fruit point nearest the sensor-facing side.
    const Eigen::Vector3f facing =
        geometry.fruitCentre - Eigen::Vector3f(0, 0, geometry.fruitWidth / 2);
    const auto pick =
        core::pickFruit(cloud, nearestOf(cloud.positions(), truth, facing, core::kPepper));
    ASSERT_TRUE(pick.found) << "seed " << seed;
    const Score s = score(truth, pick.points, core::kPepper);
    EXPECT_GT(s.precision, 0.98) << "seed " << seed;
    EXPECT_GT(s.recall, 0.9) << "seed " << seed;
  }
}

TEST(OneClick, StalkClickTakesThePeduncleDownToTheLabelledFruit) {
  for (uint64_t seed : {1001u, 1005u, 1009u}) {
    core::SynthTruth geometry;
    std::vector<uint32_t> truth;
    auto cloud = unlabelledPepper(pepperParams(seed), truth, &geometry);
    ASSERT_GE(geometry.stalk.size(), 2u);
    const Eigen::Vector3f middle = geometry.stalk[geometry.stalk.size() / 2];
    const uint32_t click = nearestOf(cloud.positions(), truth, middle, core::kPeduncle);
    // Before the fruit is labelled: the stalk's hue only, none of the red fruit.
    const Score before = score(truth, core::pickStalk(cloud, click), core::kPeduncle);
    EXPECT_GT(before.precision, 0.9) << "seed " << seed;
    EXPECT_GT(before.recall, 0.8) << "seed " << seed;
    // After: labelled points of another class stop the growth and are never taken.
    paint(cloud, truth, core::kPepper);
    const auto picked = core::pickStalk(cloud, click);
    for (uint32_t i : picked)
      ASSERT_NE(cloud.labels()[i], core::kPepper) << "seed " << seed;
    const Score after = score(truth, picked, core::kPeduncle);
    EXPECT_GT(after.recall, 0.8) << "seed " << seed;
    // A click on a stalk labelled pepper (an accepted proposal gone wrong) says that label is
    // wrong: the barrier does not hold it.
    auto wrong = cloud;
    paint(wrong, truth, core::kPeduncle);
    for (auto& l : wrong.labels())
      if (l == core::kPeduncle)
        l = core::kPepper;
    EXPECT_GT(score(truth, core::pickStalk(wrong, click), core::kPeduncle).recall, 0.8)
        << "seed " << seed;
  }
}

// The paper preset's first 12 test clouds (red, green and mixed fruit, both trips): a click
// in the middle of the fruit's visible points and one on the middle of the stalk, after the
// fruit is labelled, as the scripted annotator does. Medians against the IoU targets
// for one action each; the fruit picks of the old RGB-distance test reached 0.57-0.90 here.
TEST(OneClick, OneClickReachesTheTargetsOnMostPaperPresetClouds) {
  const auto& test = paperTestClouds();
  std::vector<double> fruitIou, stalkIou;
  for (std::size_t t = 0; t < test.size() && fruitIou.size() < 12; t += 3) {
    std::vector<uint32_t> truth;
    auto cloud = unlabelledPepper(test[t].params, truth);
    const auto& pos = cloud.positions();
    auto centreOf = [&](uint32_t cls) {
      Eigen::Vector3f c = Eigen::Vector3f::Zero();
      int n = 0;
      for (std::size_t i = 0; i < truth.size(); ++i)
        if (truth[i] == cls) {
          c += pos[i];
          ++n;
        }
      return Eigen::Vector3f(c / float(std::max(1, n)));
    };
    const auto fruit =
        core::pickFruit(cloud, nearestOf(pos, truth, centreOf(core::kPepper), core::kPepper));
    fruitIou.push_back(score(truth, fruit.points, core::kPepper).iou);
    paint(cloud, truth, core::kPepper);
    const auto stalk =
        core::pickStalk(cloud, nearestOf(pos, truth, centreOf(core::kPeduncle), core::kPeduncle));
    stalkIou.push_back(score(truth, stalk, core::kPeduncle).iou);
  }
  ASSERT_EQ(fruitIou.size(), 12u);
  std::sort(fruitIou.begin(), fruitIou.end());
  std::sort(stalkIou.begin(), stalkIou.end());
  std::cout << "one-click IoU, fruit: median " << fruitIou[6] << ", lowest " << fruitIou[0]
            << "; peduncle: median " << stalkIou[6] << ", lowest " << stalkIou[0] << "\n";
  EXPECT_GE(fruitIou[6], 0.95);
  EXPECT_GE(fruitIou[3], 0.90);
  EXPECT_GE(stalkIou[6], 0.90);
}

// The main stem: with the fruit labelled, clicks at a quarter, half and three quarters along
// the stalk of the paper preset's test clouds, with and without the stem test. Where the
// stem's hue is near the stalk's, the colour alone runs up and down the stem.
TEST(OneClick, StalkClickStopsAtTheMainStem) {
  const auto& test = paperTestClouds();
  std::vector<double> iouWith, iouWithout;
  std::size_t otherWith = 0, otherWithout = 0;
  for (std::size_t t = 0; t < test.size() && t < 36; ++t) {
    core::SynthTruth geometry;
    std::vector<uint32_t> truth;
    auto cloud = unlabelledPepper(test[t].params, truth, &geometry);
    paint(cloud, truth, core::kPepper);
    for (int q = 1; q <= 3; ++q) {
      const Eigen::Vector3f at = geometry.stalk[geometry.stalk.size() * std::size_t(q) / 4];
      const uint32_t click = nearestOf(cloud.positions(), truth, at, core::kPeduncle);
      core::StalkPickParams colourOnly;
      colourOnly.stemLength = 0;
      const auto with = core::pickStalk(cloud, click);
      const auto without = core::pickStalk(cloud, click, colourOnly);
      iouWith.push_back(score(truth, with, core::kPeduncle).iou);
      iouWithout.push_back(score(truth, without, core::kPeduncle).iou);
      for (uint32_t i : with)
        otherWith += truth[i] == core::kOtherPlant;
      for (uint32_t i : without)
        otherWithout += truth[i] == core::kOtherPlant;
    }
  }
  ASSERT_EQ(iouWith.size(), 108u);
  std::sort(iouWith.begin(), iouWith.end());
  std::sort(iouWithout.begin(), iouWithout.end());
  std::cout << "one-click peduncle IoU over 108 clicks: with the stem test median " << iouWith[54]
            << ", quartile " << iouWith[27] << ", decile " << iouWith[10]
            << ", other-plant points taken " << otherWith << "; colour only median "
            << iouWithout[54] << ", quartile " << iouWithout[27] << ", decile " << iouWithout[10]
            << ", other-plant points taken " << otherWithout << "\n";
  EXPECT_GE(iouWith[54], 0.90);
  EXPECT_GT(iouWith[27], iouWithout[27]);
  EXPECT_LT(otherWith * 20, otherWithout);
}

// A proposal as a model trained on a few strokes makes it: the fruit with holes (every fifth
// point proposed other plant), the stalk run into the stem and the leaves near it (other-plant
// points within 6 cm of the stalk's middle proposed peduncle). Refined, it is what U and J would
// label: the fruit whole and the stem off the peduncle. Painted points take no proposal.
TEST(OneClick, RefinedProposalIsWhatTheOneClickToolsLabel) {
  const auto& test = paperTestClouds();
  std::vector<double> rawPepper, rawStalk, pepper, stalk;
  for (std::size_t t = 0; t < test.size() && pepper.size() < 8; t += 4) {
    core::SynthTruth geometry;
    std::vector<uint32_t> truth;
    auto cloud = unlabelledPepper(test[t].params, truth, &geometry);
    const Eigen::Vector3f middle = geometry.stalk[geometry.stalk.size() / 2];
    std::vector<uint32_t> proposal = truth;
    std::size_t fruitSeen = 0;
    for (std::size_t i = 0; i < truth.size(); ++i) {
      if (truth[i] == core::kPepper && ++fruitSeen % 5 == 0)
        proposal[i] = core::kOtherPlant;
      if (truth[i] == core::kOtherPlant && (cloud.positions()[i] - middle).norm() < 0.06f)
        proposal[i] = core::kPeduncle;
    }
    // Two painted points: one of the fruit, one of the stem.
    const uint32_t paintedFruit =
        nearestOf(cloud.positions(), truth, geometry.fruitCentre, core::kPepper);
    const uint32_t paintedOther = nearestOf(cloud.positions(), truth, middle, core::kOtherPlant);
    cloud.labels()[paintedFruit] = core::kPepper;
    cloud.labels()[paintedOther] = core::kOtherPlant;
    proposal[paintedFruit] = proposal[paintedOther] = 0;
    auto iouOf = [&](const std::vector<uint32_t>& p, uint32_t cls) {
      std::vector<uint32_t> points;
      for (uint32_t i = 0; i < p.size(); ++i)
        if (p[i] == cls || cloud.labels()[i] == cls)
          points.push_back(i);
      return score(truth, points, cls).iou;
    };
    rawPepper.push_back(iouOf(proposal, core::kPepper));
    rawStalk.push_back(iouOf(proposal, core::kPeduncle));
    ASSERT_EQ(core::refineProposal(cloud, proposal), 1) << test[t].id;
    EXPECT_EQ(proposal[paintedFruit], 0u);
    EXPECT_EQ(proposal[paintedOther], 0u);
    pepper.push_back(iouOf(proposal, core::kPepper));
    stalk.push_back(iouOf(proposal, core::kPeduncle));
  }
  ASSERT_EQ(pepper.size(), 8u);
  for (auto* v : {&rawPepper, &rawStalk, &pepper, &stalk})
    std::sort(v->begin(), v->end());
  std::cout << "proposal IoU, raw: pepper median " << rawPepper[4] << ", peduncle " << rawStalk[4]
            << "; refined: pepper " << pepper[4] << " (lowest " << pepper[0] << "), peduncle "
            << stalk[4] << " (lowest " << stalk[0] << ")\n";
  EXPECT_GE(pepper[4], 0.95);
  EXPECT_GE(stalk[4], 0.90);
  EXPECT_GT(pepper[4], rawPepper[4]);
  EXPECT_GT(stalk[4], rawStalk[4]);
}

TEST(OneClick, ARefinedProposalKeepsBothColoursOfAMixedFruit) {
  // A red-and-green pepper proposed exactly: the click in its middle takes one hue, and the
  // proposed pepper of the other within the fruit's reach stays pepper.
  std::vector<double> iou;
  for (uint64_t seed : {11u, 12u, 13u, 14u, 15u, 16u}) {
    core::SynthParams params = pepperParams(seed);
    params.colour = core::PepperColour::Mixed;
    std::vector<uint32_t> truth;
    auto cloud = unlabelledPepper(params, truth);
    std::vector<uint32_t> proposal = truth;
    if (core::refineProposal(cloud, proposal) == 0)
      continue;
    std::vector<uint32_t> pepper;
    for (uint32_t i = 0; i < proposal.size(); ++i)
      if (proposal[i] == core::kPepper)
        pepper.push_back(i);
    iou.push_back(score(truth, pepper, core::kPepper).iou);
  }
  ASSERT_GE(iou.size(), 4u);
  std::sort(iou.begin(), iou.end());
  std::cout << "mixed fruits, refined pepper IoU: lowest " << iou.front() << ", median "
            << iou[iou.size() / 2] << "\n";
  // Measured: lowest 0.986; 0.963 when the other colour became other plant.
  EXPECT_GE(iou.front(), 0.975);
}

TEST(OneClick, AProposalWithoutAFruitStaysAsItWas) {
  std::vector<uint32_t> truth;
  auto cloud = unlabelledPepper(pepperParams(1001), truth);
  std::vector<uint32_t> proposal(truth.size(), core::kOtherPlant);
  for (std::size_t i = 0; i < truth.size(); i += 50)
    proposal[i] = core::kPepper;  // scattered: no cluster as large as a fruit
  const auto before = proposal;
  EXPECT_EQ(core::refineProposal(cloud, proposal), 0);
  EXPECT_EQ(proposal, before);
  // A proposal of another cloud's size is not this cloud's: left as it is.
  std::vector<uint32_t> shorter(truth.begin(), truth.begin() + truth.size() / 2);
  const auto shorterBefore = shorter;
  EXPECT_EQ(core::refineProposal(cloud, shorter), 0);
  EXPECT_EQ(shorter, shorterBefore);
}

TEST(OneClick, OutOfRangeSeedsPickNothing) {
  const auto cloud = core::generatePepperCloud(pepperParams(1));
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

namespace {

/// The scenes preset's 50-50 test clouds, the first `count` of them.
std::vector<core::SynthCloudSpec> sceneTestClouds(std::size_t count) {
  const auto spec = core::scenesPreset();
  std::vector<core::SynthCloudSpec> out;
  for (const auto& id : spec.splits.at("50-50").test)
    for (const auto& c : spec.clouds)
      if (c.id == id && out.size() < count)
        out.push_back(c);
  return out;
}

}  // namespace

TEST(OneClick, FruitsAreFoundByTheirShapeInMultiPepperScenes) {
  std::size_t peppers = 0, found = 0, proposedPepper = 0, rightPepper = 0;
  for (const auto& spec : sceneTestClouds(4)) {
    core::CloudTruth cuts;
    auto cloud = core::generateCloud(spec.params, &cuts);
    const auto truth = cloud.labels();
    std::fill(cloud.labels().begin(), cloud.labels().end(), core::kUnlabelled);
    // One painted point stays as it is.
    cloud.labels()[0] = core::kOtherPlant;
    std::vector<uint32_t> proposal;
    const int fruits = core::proposeByShape(cloud, proposal);
    ASSERT_EQ(proposal.size(), cloud.size());
    EXPECT_EQ(proposal[0], 0u) << spec.id;
    EXPECT_GT(fruits, 0) << spec.id;
    // Each pepper of the truth: its points (nearest fruit centre), found when most are proposed.
    std::vector<std::size_t> total(cuts.peppers.size(), 0), covered(cuts.peppers.size(), 0);
    for (std::size_t i = 0; i < truth.size(); ++i) {
      if (proposal[i] == core::kPepper) {
        ++proposedPepper;
        rightPepper += truth[i] == core::kPepper;
      }
      if (truth[i] != core::kPepper)
        continue;
      std::size_t best = 0;
      for (std::size_t k = 1; k < cuts.peppers.size(); ++k)
        if ((cloud.positions()[i] - cuts.peppers[k].fruitCentre).norm() <
            (cloud.positions()[i] - cuts.peppers[best].fruitCentre).norm())
          best = k;
      ++total[best];
      covered[best] += proposal[i] == core::kPepper;
    }
    for (std::size_t k = 0; k < total.size(); ++k) {
      ++peppers;
      found += 2 * covered[k] > total[k];
    }
    // No proposed class where a point is painted; every unlabelled point has one.
    for (std::size_t i = 1; i < proposal.size(); ++i)
      ASSERT_NE(proposal[i], 0u) << spec.id << " point " << i;
  }
  const double precision = double(rightPepper) / double(std::max<std::size_t>(1, proposedPepper));
  std::cout << "found by shape: " << found << " of " << peppers << " peppers, "
            << "proposed pepper " << precision << " right\n";
  EXPECT_GE(4 * found, 3 * peppers);  // measured 14 of 15
  EXPECT_GE(precision, 0.85);         // measured 0.95
}

TEST(OneClick, ASphereIsFoundAndAPlaneIsNot) {
  // A red ball of 4 cm radius seen from the sensor (the cap facing it, 2 mm spacing) before a
  // green plane 3 cm behind it: one fruit, of the ball's radius, on the ball's points only.
  core::LabeledCloud cloud;
  const Eigen::Vector3f centre(0.1f, -0.2f, 0.6f);
  for (float y = -0.15f; y <= 0.15f; y += 0.002f)
    for (float x = -0.15f; x <= 0.15f; x += 0.002f)
      cloud.addPoint(centre + Eigen::Vector3f(x, y, 0.07f), core::Rgb{40, 150, 40});
  const std::size_t plane = cloud.size();
  for (float t = 0; t < 1.5f; t += 0.05f)
    for (float a = 0; a < 2 * 3.14159f; a += 0.05f / std::max(0.05f, std::sin(t))) {
      const Eigen::Vector3f d(std::sin(t) * std::cos(a), std::sin(t) * std::sin(a), -std::cos(t));
      cloud.addPoint(centre + 0.04f * d, core::Rgb{200, 30, 20});
    }
  const auto fruits = core::findFruits(cloud);
  ASSERT_EQ(fruits.size(), 1u);
  EXPECT_NEAR(fruits[0].radius, 0.04f, 0.003f);
  EXPECT_LT((fruits[0].centre - centre).norm(), 0.005f);
  ASSERT_FALSE(fruits[0].points.empty());
  EXPECT_GE(fruits[0].points.front(), plane);
  EXPECT_GE(fruits[0].points.size(), (cloud.size() - plane) * 9 / 10);

  // Parameters that allow no vote find nothing (no crash, no undefined shift).
  for (float step : {0.0f, -0.005f, 0.004f}) {  // 0.004: 9 radius steps, more than the key holds
    core::FruitFindParams bad;
    bad.radiusStep = step;
    EXPECT_TRUE(core::findFruits(cloud, bad).empty()) << step;
  }
  core::FruitFindParams noCell;
  noCell.voteCell = 0;
  EXPECT_TRUE(core::findFruits(cloud, noCell).empty());

  core::LabeledCloud flat;
  for (std::size_t i = 0; i < plane; ++i)
    flat.addPoint(cloud.positions()[i], cloud.colours()[i]);
  EXPECT_TRUE(core::findFruits(flat).empty());
  std::vector<uint32_t> proposal{1, 2, 3};
  EXPECT_EQ(core::proposeByShape(flat, proposal), 0);
  EXPECT_EQ(proposal, std::vector<uint32_t>(flat.size(), 0u));
}
