// Guards against a validation on painted labels that reads what it cannot deliver: random
// points held out of one cloud are near copies of their training neighbours, so that figure is
// optimistic; spatial blocks (with a margin) read close to what another capture gives.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "peduncle/core/detector/Detector.h"
#include "peduncle/core/detector/NamedConfig.h"
#include "peduncle/core/eval/Holdout.h"
#include "peduncle/core/synth/Synth.h"

using namespace peduncle;

namespace {

core::LabeledCloud pepper(uint64_t seed) {
  core::SynthParams p;
  p.seed = seed;
  return core::generatePepperCloud(p);
}

struct Roles {
  std::size_t positives = 0, negatives = 0;
};

Roles rolesOf(const std::vector<std::pair<uint32_t, uint32_t>>& held, const core::ClassRoles& r) {
  Roles out;
  for (const auto& [i, label] : held)
    (r.roleOf(label) > 0 ? out.positives : out.negatives) += r.roleOf(label) != 0;
  return out;
}

TEST(Holdout, BlocksKeepAMarginAndBothClassesOnEachSide) {
  const core::ClassRoles roles;
  core::LabeledCloud cloud = pepper(1001);
  const core::LabeledCloud original = cloud;
  const core::HoldoutOptions options;
  const auto holdout = core::holdOut({&cloud}, roles, core::HoldoutKind::SpatialBlocks, options);
  ASSERT_EQ(holdout.kind, core::HoldoutKind::SpatialBlocks) << holdout.describe();
  ASSERT_EQ(holdout.held.size(), 1u);
  const Roles held = rolesOf(holdout.held[0], roles);
  EXPECT_GT(held.positives, 0u);
  EXPECT_GT(held.negatives, 0u);
  EXPECT_GE(holdout.heldUnits, 2u);
  EXPECT_LT(holdout.heldUnits, holdout.units);
  std::size_t trainPositives = 0, trainNegatives = 0, cleared = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const int role = roles.roleOf(cloud.labels()[i]);
    trainPositives += role > 0;
    trainNegatives += role < 0;
    cleared += cloud.labels()[i] != original.labels()[i];
  }
  EXPECT_GT(trainPositives, 0u);
  EXPECT_GT(trainNegatives, 0u);
  // Every held point and every margin point lost its label; nothing else changed.
  EXPECT_EQ(cleared, holdout.held[0].size() + holdout.leftOut);
  for (const auto& [i, label] : holdout.held[0])
    EXPECT_EQ(label, original.labels()[i]);
  // No training point lies within the margin of a held-out one.
  float nearest = 1e9f;
  for (const auto& [h, label] : holdout.held[0])
    for (std::size_t i = 0; i < cloud.size(); ++i)
      if (roles.roleOf(cloud.labels()[i]) != 0)
        nearest = std::min(nearest, (cloud.positions()[i] - cloud.positions()[h]).norm());
  EXPECT_GE(nearest, float(options.margin) - 1e-6f);
  EXPECT_NE(holdout.describe().find("spatial blocks"), std::string::npos);

  // The same seed holds out the same points.
  core::LabeledCloud again = original;
  const auto repeat = core::holdOut({&again}, roles, core::HoldoutKind::SpatialBlocks, options);
  EXPECT_EQ(repeat.held, holdout.held);
}

TEST(Holdout, SeveralLabelledCloudsHoldOutWholeClouds) {
  const core::ClassRoles roles;
  // Four small labelled patches: a 1 cm strip of peduncle beside pepper, and unlabelled points.
  std::vector<core::LabeledCloud> clouds(4);
  for (auto& c : clouds)
    for (float x = 0; x < 0.1f; x += 0.002f)
      for (float y = 0; y < 0.1f; y += 0.002f)
        c.addPoint({x, y, 0.5f}, {90, 90, 90},
                   x < 0.01f ? core::kPeduncle : (x < 0.08f ? core::kPepper : core::kUnlabelled));
  std::vector<core::LabeledCloud*> pointers;
  for (auto& c : clouds)
    pointers.push_back(&c);
  const auto holdout = core::holdOut(pointers, roles, core::HoldoutKind::SpatialBlocks);
  ASSERT_EQ(holdout.kind, core::HoldoutKind::WholeClouds);
  EXPECT_EQ(holdout.units, 4u);
  EXPECT_EQ(holdout.heldUnits, 1u);  // 25 % of four
  std::size_t whole = 0;
  for (std::size_t c = 0; c < clouds.size(); ++c) {
    const bool held = !holdout.held[c].empty();
    std::size_t labelled = 0;
    for (uint32_t l : clouds[c].labels())
      labelled += roles.roleOf(l) != 0;
    // A held cloud gave up every labelled point; the others kept theirs.
    if (held)
      EXPECT_EQ(labelled, 0u);
    else
      EXPECT_GT(labelled, 0u);
    whole += held;
  }
  EXPECT_EQ(whole, 1u);
  EXPECT_EQ(holdout.describe(), "whole clouds: 1 of 4 held out");
}

TEST(Holdout, TooFewTargetBlocksHoldNothingOut) {
  // The target class in one small spot: no block split keeps it on both sides.
  core::LabeledCloud c;
  for (float x = 0; x < 0.1f; x += 0.002f)
    for (float y = 0; y < 0.1f; y += 0.002f)
      c.addPoint({x, y, 0.5f}, {90, 90, 90},
                 x < 0.004f && y < 0.004f ? core::kPeduncle : core::kPepper);
  const auto before = c.labels();
  const auto holdout = core::holdOut({&c}, core::ClassRoles{}, core::HoldoutKind::SpatialBlocks);
  EXPECT_EQ(holdout.kind, core::HoldoutKind::None);
  EXPECT_EQ(c.labels(), before);
  EXPECT_FALSE(holdout.describe().empty());
}

/// Trains the paper's configuration on `train` after holding out `kind`; the AUC of the held
/// points.
double heldOutAuc(const core::PreparedCloud& train, core::HoldoutKind kind, std::string* what) {
  auto config = core::namedConfig("paper").value();
  config.train.maxSamples = 3000;
  std::vector<core::PreparedCloud> clouds{train};
  const auto holdout = core::holdOut({&clouds[0].cloud}, config.train.roles(), kind);
  *what = holdout.describe();
  auto model = core::trainDetector({&clouds[0]}, config);
  EXPECT_TRUE(model.ok());
  if (!model.ok())
    return 0;
  auto summary = core::summarise(core::scoreHeldOut(model.value(), clouds, holdout));
  EXPECT_TRUE(summary.ok());
  return summary.ok() ? summary.value().curve.aucPr : 0;
}

TEST(Holdout, RandomPointsAreOptimisticAgainstBlocksAndAnotherCapture) {
  // Three synthetic captures, each trained on alone and checked three ways: random points of
  // it held out, spatial blocks of it held out, and the next capture of the same kind. One
  // split is noisy (one capture's peduncle is easy, another's hard), so the means are compared.
  auto config = core::namedConfig("paper").value();
  config.train.maxSamples = 3000;
  double random = 0, blocks = 0, other = 0;
  const std::vector<uint64_t> seeds{1001, 1003, 1005};
  for (const uint64_t seed : seeds) {
    auto a = core::prepareCloud(pepper(seed), "a", config.preprocess, config.features);
    auto b = core::prepareCloud(pepper(seed + 1), "b", config.preprocess, config.features);
    ASSERT_TRUE(a.ok() && b.ok());
    std::string randomWhat, blocksWhat;
    const double r = heldOutAuc(a.value(), core::HoldoutKind::RandomPoints, &randomWhat);
    const double k = heldOutAuc(a.value(), core::HoldoutKind::SpatialBlocks, &blocksWhat);
    // What the model of the whole capture gives on another one: every labelled point of it.
    auto whole = core::trainDetector({&a.value()}, config);
    ASSERT_TRUE(whole.ok());
    core::HoldoutOptions all;
    all.share = 1.0;
    const auto onB =
        core::summarise(core::scoreHeldOut(whole.value(), {b.value()},
                                           core::holdOut({&b.value().cloud}, config.train.roles(),
                                                         core::HoldoutKind::RandomPoints, all)));
    ASSERT_TRUE(onB.ok());
    const double o = onB.value().curve.aucPr;
    std::printf("capture %d: random points %.3f, %s %.3f; the next capture %.3f\n", int(seed), r,
                blocksWhat.c_str(), k, o);
    EXPECT_GT(r, k);  // random points read higher than blocks on every capture
    random += r / double(seeds.size());
    blocks += k / double(seeds.size());
    other += o / double(seeds.size());
  }
  std::printf("mean: random points %.3f, spatial blocks %.3f, another capture %.3f\n", random,
              blocks, other);
  EXPECT_GT(random, 0.95);  // near copies: what the Train dock read before
  EXPECT_LT(std::abs(blocks - other), std::abs(random - other));
}

}  // namespace
