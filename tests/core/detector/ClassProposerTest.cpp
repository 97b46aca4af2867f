// The assist model: three classes learnt from a labelled sample of one synthetic pepper,
// proposed for another pepper of the same kind; the block scorer agrees with libsvm's own
// svm_predict; the fit is bounded and refuses one class.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <string>
#include <vector>

#include "peduncle/core/cloud/LabelSchema.h"
#include "peduncle/core/detector/ClassProposer.h"
#include "peduncle/core/synth/Synth.h"

using namespace peduncle;

namespace {

const std::vector<uint32_t> kThree{core::kPepper, core::kPeduncle, core::kOtherPlant};

struct Featured {
  core::LabeledCloud cloud;
  core::FeatureMatrix features;
};

Featured featured(uint64_t seed) {
  core::SynthParams p;
  p.seed = seed;
  Featured f;
  f.cloud = core::generatePepperCloud(p);
  f.features = core::computeFeatures(f.cloud, core::ProposerOptions::features()).value();
  return f;
}

}  // namespace

TEST(ClassProposer, LearnsThreeClassesAndProposesThemOnAnotherCloud) {
  const Featured a = featured(1001), b = featured(1002);
  const auto rows = core::sampleLabelledRows(a.features, a.cloud.labels(), kThree, 300);
  const auto counts = a.cloud.labelCounts();
  std::size_t expected = 0;
  for (uint32_t c : kThree)
    expected += std::min<std::size_t>(300, counts.count(c) ? counts.at(c) : 0);
  ASSERT_EQ(rows.rows(), expected) << "at most 300 of each class";
  auto proposer = core::ClassProposer::train({&rows});
  ASSERT_TRUE(proposer.ok()) << proposer.error().message();
  EXPECT_EQ(proposer.value().classes().size(), 3u);
  EXPECT_LE(proposer.value().supportVectors(), 900u);
  const auto proposed = proposer.value().propose(b.features, {});
  ASSERT_EQ(proposed.size(), b.cloud.size());
  // Per class recall on the other cloud: pepper and other well. The peduncle does not carry
  // across clouds with these features (0.17 here; the paper's binary AUC is 0.71): the
  // one-click stalk and the open cloud's own strokes label it.
  std::map<uint32_t, std::pair<int, int>> hit;  // class -> (right, total)
  for (std::size_t i = 0; i < proposed.size(); ++i) {
    auto& h = hit[b.cloud.labels()[i]];
    h.first += proposed[i] == b.cloud.labels()[i];
    ++h.second;
  }
  EXPECT_GT(double(hit[core::kPepper].first) / hit[core::kPepper].second, 0.9);
  EXPECT_GT(double(hit[core::kOtherPlant].first) / hit[core::kOtherPlant].second, 0.9);
}

TEST(ClassProposer, ReportsTheFitAndStopsInsideItWhenCancelled) {
  // A hard fit (a large C over many rows): libsvm reports as it goes (a dot every 1000
  // iterations); after a cancel at its first report nothing more is reported and the fit is
  // dropped as cancelled (at this size it runs to its end inside libsvm, which leaks nothing).
  const Featured a = featured(1003);
  const auto rows = core::sampleLabelledRows(a.features, a.cloud.labels(), kThree, 1500);
  core::ProposerOptions options;
  options.C = 1e5;
  std::vector<std::string> messages;
  core::Progress* self = nullptr;
  core::Progress progress([&](double, const std::string& m) {
    messages.push_back(m);
    if (m.rfind("libsvm:", 0) == 0)
      self->cancel();
  });
  self = &progress;
  auto proposer = core::ClassProposer::train({&rows}, options, &progress);
  ASSERT_FALSE(messages.empty());
  EXPECT_EQ(messages.front().rfind("Training 3-class assist SVM on ", 0), 0u) << messages.front();
  ASSERT_GE(messages.size(), 2u) << "no report from inside the fit";
  EXPECT_EQ(messages[1].rfind("libsvm: ", 0), 0u) << messages[1];
  ASSERT_FALSE(proposer.ok());
  EXPECT_TRUE(proposer.error().isCancelled()) << proposer.error().message();
  EXPECT_EQ(messages.size(), 2u) << "the fit went on after the cancel";
}

TEST(ClassProposer, BlockScoringVotesAsLibsvmDoes) {
  const Featured a = featured(1003);
  const auto rows = core::sampleLabelledRows(a.features, a.cloud.labels(), kThree, 200);
  auto proposer = core::ClassProposer::train({&rows});
  ASSERT_TRUE(proposer.ok());
  std::vector<uint32_t> some;
  for (uint32_t i = 0; i < a.cloud.size(); i += 3)
    some.push_back(i);
  const auto fast = proposer.value().propose(a.features, some);
  const auto reference = proposer.value().proposeWithLibsvm(a.features, some);
  ASSERT_EQ(fast.size(), some.size());
  ASSERT_EQ(reference.size(), some.size());
  std::size_t same = 0;
  for (std::size_t k = 0; k < some.size(); ++k)
    same += fast[k] == reference[k];
  // Float kernel values against libsvm's doubles: only votes within rounding may differ.
  EXPECT_GE(double(same) / double(some.size()), 0.995);
}

TEST(ClassProposer, NeedsTwoClassesAndTheTrainedDimension) {
  const Featured a = featured(1004);
  const auto pepperOnly =
      core::sampleLabelledRows(a.features, a.cloud.labels(), {core::kPepper}, 100);
  auto refused = core::ClassProposer::train({&pepperOnly});
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().kind, core::ErrorKind::Invalid);
  const auto rows = core::sampleLabelledRows(a.features, a.cloud.labels(), kThree, 50);
  auto proposer = core::ClassProposer::train({&rows, nullptr});
  ASSERT_TRUE(proposer.ok());
  core::FeatureMatrix narrow;
  narrow.values.resize(4, 3);
  EXPECT_TRUE(proposer.value().propose(narrow, {}).empty());
}
