// Live mode: one retrain (fit on the painted points, then score every point of the open cloud)
// on a synthetic scene of ~100,000 points with 5,000 painted points. Budget: <= 1 s on 2 cores,
// features excluded (LiveTrainer computes them once per cloud). The references, measured in
// the same run, are the same work from scratch: features of the whole cloud (paper features,
// no preprocessing, as live mode), fit and score, with the same SVM settings, features and
// labels as the retrain each is compared with: BM_FromScratchLive uses the live settings
// (liveConfig(): unscaled, gamma 0.001, C 10), BM_FromScratchPaper the paper's (the CLI's
// defaults: gamma 0.01, C 100). Every ratio names both sides; where the sides differ in one
// thing (settings, labels) the names say which.
//
//   ./build/tests/bench/peduncle_bench_live                  # timings and ratios
//   ./build/tests/bench/peduncle_bench_live --quality paper  # the study behind liveConfig()
//   ./build/tests/bench/peduncle_bench_live --quality best   #   (the same, `best` features)
//
// The scene: clouds of the paper preset (core SynthDataset: trips 1 and 2, red, green and
// mixed) side by side, 0.3 m apart, until 100,000 points. The user paints the left half (of
// the calyx centre, so through the peduncle) of the first peppers until 5,000 labelled points
// are painted. Each run reports the trapezoidal PR AUC on the unpainted right halves of those
// peppers (auc_half) and on the peppers nobody painted (auc_other), with their positive rates
// (base_*), the support vectors and the train and score seconds of the last retrain. Timed:
// the live parameters and the paper's, each at 5,000 and at a 2,000-point cap; random labels
// (the worst case: nearly every fitted point a support vector); the `best` features.
//
// --quality: every sixth cloud of the paper preset on its own (12 clouds, one pepper each, as
// the paper captures them), painted on the left half, scored on the right half, for a grid of
// training settings; prints the mean AUC, mean support vectors per 1,000 fitted points and the
// mean retrain time of each setting.

#include <omp.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "RatioReporter.h"
#include "peduncle/core/base/Random.h"
#include "peduncle/core/cloud/LabelSchema.h"
#include "peduncle/core/detector/LiveTrainer.h"
#include "peduncle/core/detector/NamedConfig.h"
#include "peduncle/core/eval/Evaluate.h"
#include "peduncle/core/synth/Synth.h"
#include "peduncle/core/synth/SynthDataset.h"

using namespace peduncle;

namespace {

constexpr std::size_t kScenePoints = 100000;
constexpr std::size_t kPainted = 5000;

/// Labels with the left half (x below the calyx centre) of the labelled points painted;
/// `heldOut` marks the labelled right half.
struct Painting {
  std::vector<uint32_t> painted;
  std::vector<uint8_t> heldOut;
};

struct Scene {
  core::LabeledCloud cloud;
  std::vector<uint32_t> painted;  ///< 5,000 labelled points, the rest 0
  /// Held out: 1 = a labelled point in the unpainted half of a painted pepper, 2 = a labelled
  /// point of a pepper nobody painted.
  std::vector<uint8_t> heldOut;
  std::size_t peppers = 0, paintedPeppers = 0;
  Scene() {
    const auto preset = core::paperPreset();
    std::vector<float> centreX;  // per point: its pepper's calyx centre
    std::vector<std::size_t> pepperOf;
    for (std::size_t k = 0; cloud.size() < kScenePoints; k += 4, ++peppers) {
      core::SynthTruth truth;
      const auto one =
          core::generatePepperCloud(preset.clouds[k % preset.clouds.size()].params, &truth);
      const int row = peppers / 4;  // four peppers a row
      const Eigen::Vector3f shift(0.3f * float(peppers % 4) - 0.45f, 0.3f * float(row) - 0.3f,
                                  0.0f);
      for (std::size_t i = 0; i < one.size(); ++i) {
        cloud.addPoint(one.positions()[i] + shift, one.colours()[i], one.labels()[i]);
        centreX.push_back(truth.calyxCentre.x() + shift.x());
        pepperOf.push_back(peppers);
      }
    }
    painted.assign(cloud.size(), core::kUnlabelled);
    heldOut.assign(cloud.size(), 0);
    std::size_t taken = 0;
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      if (cloud.labels()[i] == core::kUnlabelled)
        continue;
      const bool left = cloud.positions()[i].x() < centreX[i];
      const bool painting = pepperOf[i] < paintedPeppers || taken < kPainted;
      if (!painting) {
        heldOut[i] = 2;
      } else if (!left) {
        heldOut[i] = 1;
      } else if (taken < kPainted) {
        painted[i] = cloud.labels()[i];
        ++taken;
        paintedPeppers = pepperOf[i] + 1;
      }
    }
  }
};

const Scene& scene() {
  static const Scene s;
  return s;
}

/// Features of the scene, computed once (they are not what is measured).
const core::LiveTrainer& trainer() {
  static const core::LiveTrainer t(scene().cloud, core::DetectorConfig{});
  return t;
}

struct Setting {
  std::string name;
  bool standardise;
  double gamma, C;
  std::size_t maxSamples = kPainted;
  double eps = 1e-3;
};

core::TrainOptions optionsFor(const Setting& s) {
  core::TrainOptions o = core::LiveTrainer::liveConfig().train;
  o.standardise = s.standardise;
  o.svm.gamma = s.gamma;
  o.svm.C = s.C;
  o.svm.eps = s.eps;
  o.maxSamples = s.maxSamples;
  return o;
}

/// Trapezoidal PR AUC of the points with heldOut[i] == kind.
double heldOutAuc(const core::LabeledCloud& cloud, const std::vector<uint8_t>& heldOut,
                  const std::vector<float>& scores, uint8_t kind, double* base = nullptr) {
  std::vector<float> s;
  std::vector<uint8_t> positive;
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (heldOut[i] == kind) {
      s.push_back(scores[i]);
      positive.push_back(cloud.labels()[i] == core::kPeduncle);
    }
  auto curve = core::precisionRecall(s, positive);
  if (!curve.ok() || curve.value().positives == 0)
    return -1;
  if (base)
    *base = double(curve.value().positives) / double(curve.value().points);
  return curve.value().aucPr;
}

void report(benchmark::State& state, const core::LiveTrainer::Result& r) {
  if (!r.trained) {
    state.SkipWithError(r.message.c_str());
    return;
  }
  const auto& s = scene();
  double base1 = 0, base2 = 0;
  state.counters["auc_half"] = heldOutAuc(s.cloud, s.heldOut, r.scores, 1, &base1);
  state.counters["auc_other"] = heldOutAuc(s.cloud, s.heldOut, r.scores, 2, &base2);
  state.counters["base_half"] = base1;
  state.counters["base_other"] = base2;
  state.counters["svs"] = double(r.supportVectors);
  state.counters["fit"] = double(r.trainPoints);
  state.counters["train_s"] = r.trainSeconds;
  state.counters["score_s"] = r.scoreSeconds;
}

// One retrain on the cached features: what live mode does after each stroke.
void retrain(benchmark::State& state, const core::LiveTrainer& t,
             const std::vector<uint32_t>& labels, const core::TrainOptions& options) {
  core::LiveTrainer::Result r;
  for (auto _ : state)
    r = t.retrain(labels, options);
  report(state, r);
}

// The references: features of the whole cloud, fit and score, from scratch, with the given
// training options (no preprocessing on either side).
void fromScratch(benchmark::State& state, const core::TrainOptions& options) {
  core::LiveTrainer::Result r;
  for (auto _ : state) {
    core::LiveTrainer t(scene().cloud, core::DetectorConfig{});
    r = t.retrain(scene().painted, options);
  }
  report(state, r);
}
void BM_FromScratchLive(benchmark::State& s) {
  fromScratch(s, trainer().config().train);
}
void BM_FromScratchPaper(benchmark::State& s) {
  fromScratch(s, core::DetectorConfig{}.train);
}

/// The painted points with random labels, half of them peduncle: nothing to learn, so nearly
/// every fitted point becomes a support vector; the worst case for scoring.
const std::vector<uint32_t>& randomPainting() {
  static const std::vector<uint32_t> labels = [] {
    std::vector<uint32_t> l = scene().painted;
    core::Random rng(5);
    for (auto& v : l)
      if (v != core::kUnlabelled)
        v = rng.uniform() < 0.5 ? core::kPeduncle : core::kOtherPlant;
    return l;
  }();
  return labels;
}

// The live defaults (liveConfig() of the paper features: unscaled, gamma 0.001, C 10) and the
// paper's training (unscaled, gamma 0.01, C 100), both on 5,000 and on a 2,000-point cap.
void BM_RetrainLive(benchmark::State& s) {
  retrain(s, trainer(), scene().painted, trainer().config().train);
}
void BM_RetrainPaper(benchmark::State& s) {
  retrain(s, trainer(), scene().painted, core::DetectorConfig{}.train);
}
void BM_RetrainLiveCap2000(benchmark::State& s) {
  auto o = trainer().config().train;
  o.maxSamples = 2000;
  retrain(s, trainer(), scene().painted, o);
}
void BM_RetrainPaperCap2000(benchmark::State& s) {
  auto o = core::DetectorConfig{}.train;
  o.maxSamples = 2000;
  retrain(s, trainer(), scene().painted, o);
}
// Worst case: labels with no structure, nearly every fitted point a support vector; and the
// same with a 2,000-point cap, what bounds it.
void BM_RetrainLiveRandomLabels(benchmark::State& s) {
  retrain(s, trainer(), randomPainting(), trainer().config().train);
}
void BM_RetrainLiveRandomLabelsCap2000(benchmark::State& s) {
  auto o = trainer().config().train;
  o.maxSamples = 2000;
  retrain(s, trainer(), randomPainting(), o);
}
// liveConfig() of the `best` features (hue2 + fpfh-ms + context, 108 values, standardised,
// gamma 0.005, C 1). The scene has many fruits and context assumes one, so only the time
// matters here.
void BM_RetrainLiveBestFeatures(benchmark::State& s) {
  static const core::LiveTrainer best(
      scene().cloud, core::LiveTrainer::liveConfig(core::namedConfig("best").value()));
  retrain(s, best, scene().painted, best.config().train);
}

BENCHMARK(BM_FromScratchLive)->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();
BENCHMARK(BM_FromScratchPaper)->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();
BENCHMARK(BM_RetrainLive)->Unit(benchmark::kMillisecond)->Iterations(5)->UseRealTime();
BENCHMARK(BM_RetrainPaper)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();
BENCHMARK(BM_RetrainLiveCap2000)->Unit(benchmark::kMillisecond)->Iterations(5)->UseRealTime();
BENCHMARK(BM_RetrainPaperCap2000)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();
BENCHMARK(BM_RetrainLiveRandomLabels)->Unit(benchmark::kMillisecond)->Iterations(2)->UseRealTime();
BENCHMARK(BM_RetrainLiveRandomLabelsCap2000)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3)
    ->UseRealTime();
BENCHMARK(BM_RetrainLiveBestFeatures)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();

int quality(const std::string& features) {
  core::DetectorConfig config = core::LiveTrainer::liveConfig(core::namedConfig(features).value());
  // Unscaled ("raw") and standardised features, gamma x C, and the paper's setting with a
  // looser libsvm stopping tolerance.
  std::vector<Setting> grid;
  char name[64];
  for (double g : {0.0003, 0.001, 0.003, 0.01})
    for (double c : {1.0, 10.0, 100.0}) {
      std::snprintf(name, sizeof(name), "raw g%g C%g", g, c);
      grid.push_back({name, false, g, c});
    }
  for (double g : {0.005, 0.02, 0.1})
    for (double c : {1.0, 10.0}) {
      std::snprintf(name, sizeof(name), "std g%g C%g", g, c);
      grid.push_back({name, true, g, c});
    }
  grid.push_back({"raw g0.01 C100 eps0.01", false, 0.01, 100, kPainted, 1e-2});

  struct Sum {
    double auc = 0, svsPerK = 0, ms = 0;
    int clouds = 0;
  };
  std::vector<Sum> sums(grid.size());
  double baseSum = 0;
  int clouds = 0;
  const auto preset = core::paperPreset();
  for (std::size_t k = 0; k < preset.clouds.size(); k += 6) {
    core::SynthTruth truth;
    const auto cloud = core::generatePepperCloud(preset.clouds[k].params, &truth);
    Painting p;
    p.painted.assign(cloud.size(), core::kUnlabelled);
    p.heldOut.assign(cloud.size(), 0);
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      if (cloud.labels()[i] == core::kUnlabelled)
        continue;
      if (cloud.positions()[i].x() < truth.calyxCentre.x())
        p.painted[i] = cloud.labels()[i];
      else
        p.heldOut[i] = 1;
    }
    const core::LiveTrainer t(cloud, config);
    double base = 0;
    bool counted = false;
    for (std::size_t s = 0; s < grid.size(); ++s) {
      const auto r = t.retrain(p.painted, optionsFor(grid[s]));
      if (!r.trained)
        continue;
      const double auc = heldOutAuc(cloud, p.heldOut, r.scores, 1, &base);
      if (auc < 0)
        continue;
      if (!counted) {
        baseSum += base;
        ++clouds;
        counted = true;
      }
      sums[s].auc += auc;
      sums[s].svsPerK += 1000.0 * double(r.supportVectors) / double(r.trainPoints);
      sums[s].ms += 1000.0 * (r.trainSeconds + r.scoreSeconds);
      ++sums[s].clouds;
    }
    std::printf("cloud %s: %zu points, positive rate of the held-out half %.3f\n",
                preset.clouds[k].id.c_str(), cloud.size(), base);
  }
  std::printf("\nfeatures %s; held-out half, mean over %d clouds (mean positive rate %.3f):\n",
              config.features.toList().c_str(), clouds, baseSum / clouds);
  std::printf("  %-24s %8s %10s %10s\n", "setting", "AUC", "SVs/1000", "retrain ms");
  for (std::size_t s = 0; s < grid.size(); ++s) {
    const double c = std::max(1, sums[s].clouds);
    std::printf("  %-24s %8.3f %10.0f %10.1f\n", grid[s].name.c_str(), sums[s].auc / c,
                sums[s].svsPerK / c, sums[s].ms / c);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i)
    if (std::strcmp(argv[i], "--quality") == 0)
      return quality(i + 1 < argc ? argv[i + 1] : "paper");
  const auto& s = scene();
  std::size_t painted = 0, paintedPositive = 0;
  for (uint32_t l : s.painted) {
    painted += l != core::kUnlabelled;
    paintedPositive += l == core::kPeduncle;
  }
  std::printf(
      "scene: %zu points from %zu synthetic peppers, %zu painted (%zu peduncle) on %zu "
      "of them; features %s (%d), %d threads\n",
      s.cloud.size(), s.peppers, painted, paintedPositive, s.paintedPeppers,
      trainer().config().features.toList().c_str(), trainer().config().features.dimension(),
      omp_get_max_threads());
  return bench::runWithRatios(argc, argv,
                              {// Same settings, features and labels on both sides.
                               {"BM_RetrainLive", "BM_FromScratchLive"},
                               {"BM_RetrainPaper", "BM_FromScratchPaper"},
                               // One difference each, named: settings; labels; features.
                               {"BM_RetrainLive", "BM_RetrainPaper"},
                               {"BM_RetrainLiveRandomLabels", "BM_RetrainLive"},
                               {"BM_RetrainLiveBestFeatures", "BM_RetrainLive"}});
}
