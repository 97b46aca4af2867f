// Cut-pose speed. (1) From scores to poses on a 300K-point frame (20 crop-row scenes side by
// side, ~80 peppers; the detector's real scores, fruit from the labels) against scoring those
// points with the batched predictor, in the same run; goal: poses <= 50 ms. (2) A whole frame
// for the robot on the 307,200-point PCL capture: `cutpose`'s path (read, SOR, voxel grid,
// normals, FPFH, HSV, scores, fruit model, poses) against `predict`'s path (read to scores) on
// the same file.
//
//   ./build/tests/bench/peduncle_bench_cutpose
//
// The models are trained at start-up on two generated scenes (paper config, 3,000 points each).

#include <chrono>
#include <cstdio>

#include "RatioReporter.h"
#include "peduncle/core/cloud/LabelSchema.h"
#include "peduncle/core/detector/BatchPredictor.h"
#include "peduncle/core/detector/Detector.h"
#include "peduncle/core/pose/CloudCuts.h"
#include "peduncle/core/synth/Synth.h"

using namespace peduncle;

namespace {

struct Fixture {
  core::Model detector, pepper;
  core::LabeledCloud frame;  ///< the 20 scenes side by side
  std::vector<float> frameScores;
  std::vector<uint8_t> frameFruit;
  Fixture() {
    std::vector<core::PreparedCloud> train;
    core::DetectorConfig config;
    config.train.maxSamples = 3000;
    for (uint64_t seed : {901u, 902u}) {
      core::SynthParams p;
      p.seed = seed;
      p.colour = core::PepperColour::Mixed;
      p.minPeppers = 3;
      p.maxPeppers = 5;
      auto prepared = core::prepareCloud(core::generateSceneCloud(p), "train", config.preprocess,
                                         config.features);
      if (!prepared.ok())
        std::abort();
      train.push_back(std::move(prepared).value());
    }
    std::vector<const core::PreparedCloud*> inputs;
    for (const auto& t : train)
      inputs.push_back(&t);
    auto d = core::trainDetector(inputs, config);
    config.train.positiveLabel = core::kPepper;
    auto f = core::trainDetector(inputs, config);
    if (!d.ok() || !f.ok())
      std::abort();
    detector = std::move(d).value();
    pepper = std::move(f).value();
    // The frame: raw (not voxelled) scenes until 300K points, scored once here.
    for (uint64_t k = 0; frame.size() < 300000; ++k) {
      core::SynthParams p;
      p.seed = 1000 + k;
      p.colour = core::PepperColour::Mixed;
      p.minPeppers = 3;
      p.maxPeppers = 5;
      const auto scene = core::generateSceneCloud(p);
      auto prepared =
          core::prepareCloud(scene, "frame", core::PreprocessConfig{}, detector.features);
      if (!prepared.ok())
        std::abort();
      const auto scores = core::BatchPredictor(detector).decision(prepared.value().features);
      const auto& c = prepared.value().cloud;
      const Eigen::Vector3f offset(0.5f * static_cast<float>(k % 5),
                                   0.4f * static_cast<float>(k / 5), 0);
      for (std::size_t i = 0; i < c.size() && frame.size() < 300000; ++i) {
        frame.addPoint(c.positions()[i] + offset, c.colours()[i], c.labels()[i]);
        frameScores.push_back(scores[i]);
        frameFruit.push_back(c.labels()[i] == core::kPepper ? 1 : 0);
      }
    }
    std::printf("frame: %zu points\n", frame.size());
  }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

const std::string kCapture =
    std::string(PEDUNCLE_SOURCE_DIR) + "/tests/data/milk_cartoon_all_small_clorox.pcd";

void BM_ScoresToPoses300k(benchmark::State& state) {
  auto& f = fixture();
  core::CutPoseInput in;
  in.positions = &f.frame.positions();
  in.isPepper = f.frameFruit;
  in.peduncleScores = f.frameScores;
  std::size_t peppers = 0;
  for (auto _ : state) {
    const auto poses = core::estimateCutPoses(in, core::CutPoseParams{});
    peppers = poses.size();
    benchmark::DoNotOptimize(poses.data());
  }
  state.counters["peppers"] = static_cast<double>(peppers);
}

void BM_Scoring300k(benchmark::State& state) {
  auto& f = fixture();
  auto prepared =
      core::prepareCloud(f.frame, "frame", core::PreprocessConfig{}, f.detector.features);
  if (!prepared.ok())
    std::abort();
  core::BatchPredictor predictor(f.detector);
  for (auto _ : state)
    benchmark::DoNotOptimize(predictor.decision(prepared.value().features).data());
}

void BM_WholeFrameCutpose(benchmark::State& state) {
  auto& f = fixture();
  std::size_t peppers = 0;
  for (auto _ : state) {
    auto loaded = core::readCloud(kCapture);
    if (!loaded.ok())
      std::abort();
    auto cuts = core::cutPoses(f.detector, &f.pepper, loaded.value().cloud, kCapture,
                               core::CutPoseParams{});
    if (!cuts.ok())
      std::abort();
    peppers = cuts.value().peppers.size();
  }
  state.counters["peppers"] = static_cast<double>(peppers);
}

void BM_WholeFramePredict(benchmark::State& state) {
  auto& f = fixture();
  for (auto _ : state) {
    auto prepared = core::prepareCloud(kCapture, f.detector.preprocess, f.detector.features);
    if (!prepared.ok())
      std::abort();
    benchmark::DoNotOptimize(
        core::BatchPredictor(f.detector).decision(prepared.value().features).data());
  }
}

BENCHMARK(BM_ScoresToPoses300k)
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(3)
    ->ReportAggregatesOnly(true);
BENCHMARK(BM_Scoring300k)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->Repetitions(2)
    ->ReportAggregatesOnly(true);
BENCHMARK(BM_WholeFrameCutpose)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->Repetitions(3)
    ->ReportAggregatesOnly(true);
BENCHMARK(BM_WholeFramePredict)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->Repetitions(3)
    ->ReportAggregatesOnly(true);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  fixture();
  bench::RatioReporter reporter({{"BM_ScoresToPoses300k", "BM_Scoring300k"},
                                 {"BM_WholeFrameCutpose", "BM_WholeFramePredict"}});
  benchmark::RunSpecifiedBenchmarks(&reporter);
  return 0;
}
