// The assist dock's re-proposal after a stroke at 100K points (issue 12; goal 300 ms on 2
// cores): refit the three-class model on the bounded sample (200 rows a class) and re-score
// the unlabelled points with the block scorer (core::ClassProposer), against a reference
// measured in the same run: a full refit on every labelled point and a full re-score of
// every point with libsvm's svm_predict. Features are cached per cloud (computed once, not
// measured): the rows of synthetic peppers repeated to 100K. The refinement of the proposal by
// the one-click tools, which follows on the same worker, is timed on its own on a crop-row scene.
//
//   ./build/tests/bench/peduncle_bench_assist

#include "RatioReporter.h"
#include "peduncle/core/cloud/LabelSchema.h"
#include "peduncle/core/detector/ClassProposer.h"
#include "peduncle/core/label/OneClick.h"
#include "peduncle/core/synth/Synth.h"
#include "peduncle/core/synth/SynthDataset.h"

using namespace peduncle;

namespace {

constexpr Eigen::Index kPoints = 100'000;
const std::vector<uint32_t> kThree{core::kPepper, core::kPeduncle, core::kOtherPlant};

struct Scene {
  core::FeatureMatrix features;
  std::vector<uint32_t> truth, painted;
  Scene() {
    // Four peppers' features and labels, repeated to 100K rows.
    std::vector<core::FeatureMatrix> parts;
    std::vector<std::vector<uint32_t>> labels;
    for (uint64_t seed : {1001u, 1002u, 1003u, 1004u}) {
      core::SynthParams p;
      p.seed = seed;
      const auto cloud = core::generatePepperCloud(p);
      parts.push_back(core::computeFeatures(cloud, core::ProposerOptions::features()).value());
      labels.push_back(cloud.labels());
    }
    features.values.resize(kPoints, parts[0].cols());
    for (Eigen::Index r = 0, k = 0; r < kPoints; ++k) {
      const auto& part = parts[std::size_t(k) % parts.size()];
      const auto& l = labels[std::size_t(k) % parts.size()];
      for (Eigen::Index i = 0; i < part.rows() && r < kPoints; ++i, ++r) {
        features.values.row(r) = part.values.row(i);
        truth.push_back(l[std::size_t(i)]);
      }
    }
    // What strokes labelled so far: every 30th point (3 %), the rest unlabelled.
    painted.assign(truth.size(), core::kUnlabelled);
    for (std::size_t i = 0; i < truth.size(); i += 30)
      painted[i] = truth[i];
  }
};

const Scene& scene() {
  static const Scene s;
  return s;
}

std::vector<uint32_t> unlabelledRows(const std::vector<uint32_t>& labels) {
  std::vector<uint32_t> rows;
  for (std::size_t i = 0; i < labels.size(); ++i)
    if (labels[i] == core::kUnlabelled)
      rows.push_back(uint32_t(i));
  return rows;
}

void BM_ReproposeAfterStroke100K(benchmark::State& state) {
  const Scene& s = scene();
  std::size_t sv = 0;
  for (auto _ : state) {
    const auto rows = core::sampleLabelledRows(s.features, s.painted, kThree, 200);
    auto model = core::ClassProposer::train({&rows}).value();
    const auto proposal = model.propose(s.features, unlabelledRows(s.painted));
    benchmark::DoNotOptimize(proposal.data());
    sv = model.supportVectors();
  }
  state.counters["support_vectors"] = double(sv);
}

void BM_FullRetrainAndRescoreLibsvm100K(benchmark::State& state) {
  const Scene& s = scene();
  std::size_t sv = 0;
  for (auto _ : state) {
    const auto rows = core::sampleLabelledRows(s.features, s.painted, kThree, 0);
    auto model = core::ClassProposer::train({&rows}).value();
    const auto proposal = model.proposeWithLibsvm(s.features, {});
    benchmark::DoNotOptimize(proposal.data());
    sv = model.supportVectors();
  }
  state.counters["support_vectors"] = double(sv);
}

/// The proposal's refinement by the one-click tools (core::refineProposal), which runs after
/// the re-score on the same worker: on the scenes preset's first crop-row scene (several
/// peppers on one stem), its exact labels as the proposal with every fifth fruit point missing.
void BM_RefineProposalScene(benchmark::State& state) {
  static const core::LabeledCloud cloud = [] {
    const auto spec = core::scenesPreset();
    core::LabeledCloud c = core::generateCloud(spec.clouds.front().params);
    return c;
  }();
  std::vector<uint32_t> raw = cloud.labels();
  for (std::size_t i = 0, k = 0; i < raw.size(); ++i)
    if (raw[i] == core::kPepper && ++k % 5 == 0)
      raw[i] = core::kOtherPlant;
  core::LabeledCloud unlabelled = cloud;
  std::fill(unlabelled.labels().begin(), unlabelled.labels().end(), core::kUnlabelled);
  int fruits = 0;
  for (auto _ : state) {
    auto proposal = raw;
    fruits = core::refineProposal(unlabelled, proposal);
    benchmark::DoNotOptimize(proposal.data());
  }
  state.counters["points"] = double(cloud.size());
  state.counters["fruits"] = double(fruits);
}

}  // namespace

BENCHMARK(BM_RefineProposalScene)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();
BENCHMARK(BM_ReproposeAfterStroke100K)->Unit(benchmark::kMillisecond)->Iterations(5)->UseRealTime();
BENCHMARK(BM_FullRetrainAndRescoreLibsvm100K)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->UseRealTime();

int main(int argc, char** argv) {
  return bench::runWithRatios(
      argc, argv, {{"BM_ReproposeAfterStroke100K", "BM_FullRetrainAndRescoreLibsvm100K"}});
}
