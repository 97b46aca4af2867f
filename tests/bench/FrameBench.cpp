// A whole frame for the robot: `peduncle predict`'s path on the real 640x480 PCL capture in
// tests/data (307,200 points, 241,407 finite): read, statistical outlier removal, 3 mm voxel
// grid, normals, FPFH-33, HSV, scores, write, against the same steps done the way they were
// before they were sped up, in the same run: PCL's one-threaded StatisticalOutlierRemoval,
// separate radius searches for the normals and FPFH's two passes (NormalEstimationOMP via
// estimateNormals, FPFHEstimationOMP), and the double AVX2 scoring kernel. Each stage is
// timed on its own too, with its own reference. Goal: the frame <= 1 s on 2 cores (README,
// "Where a whole frame's time went").
//
//   ./build/tests/bench/peduncle_bench_frame
//
// The model is a paper-config one (HSV + FPFH-33, RBF gamma 0.01, C 100) trained at start-up
// on six toy scenes, as tests/bench/predict_command.sh does with the CLI.

#include <pcl/features/fpfh_omp.h>
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/search/kdtree.h>

#include <cstdio>
#include <filesystem>

#include "RatioReporter.h"
#include "TestSupport.h"
#include "ToyPepper.h"
#include "peduncle/core/detector/BatchPredictor.h"
#include "peduncle/core/detector/Detector.h"
#include "peduncle/core/features/GeometryFeatures.h"
#include "peduncle/core/features/PreparedCloud.h"
#include "peduncle/core/io/CloudIO.h"

using namespace peduncle;

namespace {

struct Fixture {
  std::string capture = test::dataFile("milk_cartoon_all_small_clorox.pcd");
  std::string out = (std::filesystem::temp_directory_path() / "peduncle-bench-frame.ply").string();
  core::Model model;
  core::LabeledCloud input;     ///< the capture as read
  core::LabeledCloud voxelled;  ///< after SOR and the voxel grid
  core::FeatureMatrix features;
  Fixture() {
    std::vector<core::PreparedCloud> train;
    core::DetectorConfig config;
    for (uint32_t seed = 1; seed <= 6; ++seed) {
      auto p = core::prepareCloud(test::toyPepper(seed, seed == 4), "toy", config.preprocess,
                                  config.features);
      if (!p.ok())
        std::abort();
      train.push_back(std::move(p).value());
    }
    std::vector<const core::PreparedCloud*> inputs;
    for (const auto& t : train)
      inputs.push_back(&t);
    auto m = core::trainDetector(inputs, config);
    auto read = core::readCloud(capture);
    if (!m.ok() || !read.ok())
      std::abort();
    model = std::move(m).value();
    input = std::move(read.value().cloud);
    auto prepared = core::prepareCloud(input, "capture", model.preprocess, model.features);
    if (!prepared.ok())
      std::abort();
    voxelled = prepared.value().cloud;
    features = prepared.value().features;
  }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

// ---- the reference steps (as before) ----

core::LabeledCloud pclSor(const core::LabeledCloud& c, const core::PreprocessConfig& pre) {
  auto xyz = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  for (const auto& p : c.positions())
    xyz->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  pcl::StatisticalOutlierRemoval<pcl::PointXYZ> sor;
  sor.setInputCloud(xyz);
  sor.setMeanK(pre.sorMeanK);
  sor.setStddevMulThresh(pre.sorStddevMul);
  pcl::Indices keep;
  sor.filter(keep);
  core::LabeledCloud kept;
  kept.setSensorPose(c.sensorPose());
  for (auto i : keep) {
    const auto k = static_cast<std::size_t>(i);
    kept.addPoint(c.positions()[k], c.colours()[k], c.labels()[k]);
  }
  return kept;
}

/// HSV + FPFH-33 with a search of its own for the normals and for each of FPFH's passes.
core::FeatureMatrix separateSearchFeatures(const core::LabeledCloud& c,
                                           const core::FeatureConfig& cfg) {
  auto hsvOnly = cfg;
  hsvOnly.geometry = core::GeometryFeature::None;
  core::FeatureMatrix fm;
  fm.values.resize(static_cast<Eigen::Index>(c.size()), 36);
  fm.values.leftCols(3) = core::computeFeatures(c, hsvOnly).value().values;
  const auto normals = core::estimateNormals(c, cfg.normalRadius);
  auto xyz = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  auto n = pcl::make_shared<pcl::PointCloud<pcl::Normal>>();
  for (std::size_t i = 0; i < c.size(); ++i) {
    const auto& p = c.positions()[i];
    xyz->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
    n->push_back(pcl::Normal(normals[i].x(), normals[i].y(), normals[i].z()));
  }
  auto tree = pcl::make_shared<pcl::search::KdTree<pcl::PointXYZ>>();
  pcl::FPFHEstimationOMP<pcl::PointXYZ, pcl::Normal, pcl::FPFHSignature33> fpfh;
  fpfh.setInputCloud(xyz);
  fpfh.setInputNormals(n);
  fpfh.setSearchMethod(tree);
  fpfh.setRadiusSearch(cfg.featureRadius);
  pcl::PointCloud<pcl::FPFHSignature33> hist;
  fpfh.compute(hist);
  for (std::size_t i = 0; i < c.size(); ++i)
    for (int b = 0; b < 33; ++b)
      fm.values(static_cast<Eigen::Index>(i), 3 + b) =
          std::isfinite(hist[i].histogram[b]) ? hist[i].histogram[b] : 0.0f;
  return fm;
}

void writeScored(core::LabeledCloud cloud, const std::vector<float>& scores) {
  std::vector<uint32_t> predicted(scores.size());
  for (std::size_t i = 0; i < scores.size(); ++i)
    predicted[i] = scores[i] >= 0 ? 2u : 0u;
  cloud.setScores(scores);
  core::WriteOptions w;
  w.extraFields = {{"predicted", &predicted}};
  if (!core::writeCloud(fixture().out, cloud, w).ok())
    std::abort();
}

// ---- whole frames ----

void BM_Frame(benchmark::State& state) {
  auto& f = fixture();
  for (auto _ : state) {
    auto p = core::prepareCloud(f.capture, f.model.preprocess, f.model.features);
    if (!p.ok())
      state.SkipWithError("prepare failed");
    const auto scores = core::BatchPredictor(f.model).decision(p.value().features);
    writeScored(std::move(p.value().cloud), scores);
  }
  state.counters["points"] = double(f.input.size());
}

void BM_FrameReference(benchmark::State& state) {
  auto& f = fixture();
  for (auto _ : state) {
    auto read = core::readCloud(f.capture);
    const auto kept = pclSor(read.value().cloud, f.model.preprocess);
    auto voxels = core::voxelGrid(kept, f.model.preprocess.voxelLeaf).value().cloud;
    const auto fm = separateSearchFeatures(voxels, f.model.features);
    core::BatchPredictor p(f.model);
    p.useDoubleKernel();
    writeScored(std::move(voxels), p.decision(fm));
  }
}

// ---- stages ----

void BM_Read(benchmark::State& state) {
  for (auto _ : state)
    benchmark::DoNotOptimize(core::readCloud(fixture().capture));
}
void BM_Sor(benchmark::State& state) {
  auto pre = fixture().model.preprocess;
  pre.voxelLeaf = 0;
  for (auto _ : state)
    benchmark::DoNotOptimize(core::preprocess(fixture().input, pre));
}
void BM_SorPcl(benchmark::State& state) {
  for (auto _ : state)
    benchmark::DoNotOptimize(pclSor(fixture().input, fixture().model.preprocess));
}
void BM_VoxelGrid(benchmark::State& state) {
  const auto kept = pclSor(fixture().input, fixture().model.preprocess);
  for (auto _ : state)
    benchmark::DoNotOptimize(core::voxelGrid(kept, fixture().model.preprocess.voxelLeaf));
}
void BM_Features(benchmark::State& state) {
  for (auto _ : state)
    benchmark::DoNotOptimize(core::computeFeatures(fixture().voxelled, fixture().model.features));
  state.counters["points"] = double(fixture().voxelled.size());
}
void BM_FeaturesSeparateSearches(benchmark::State& state) {
  for (auto _ : state)
    benchmark::DoNotOptimize(separateSearchFeatures(fixture().voxelled, fixture().model.features));
}
void BM_Score(benchmark::State& state) {
  core::BatchPredictor p(fixture().model);
  for (auto _ : state)
    benchmark::DoNotOptimize(p.decision(fixture().features));
  state.SetLabel(p.path());
  state.counters["support_vectors"] = double(fixture().model.supportVectors());
}
void BM_ScoreDouble(benchmark::State& state) {
  core::BatchPredictor p(fixture().model);
  p.useDoubleKernel();
  for (auto _ : state)
    benchmark::DoNotOptimize(p.decision(fixture().features));
  state.SetLabel(p.path());
}
void BM_Write(benchmark::State& state) {
  const std::vector<float> scores(fixture().voxelled.size(), 0.5f);
  for (auto _ : state)
    writeScored(fixture().voxelled, scores);
}

void frameBench(benchmark::internal::Benchmark* b) {
  b->Unit(benchmark::kMillisecond)
      ->Iterations(2)
      ->Repetitions(3)
      ->ReportAggregatesOnly(true)
      ->UseRealTime();
}
BENCHMARK(BM_Frame)->Apply(frameBench);
BENCHMARK(BM_FrameReference)->Apply(frameBench);
BENCHMARK(BM_Read)->Apply(frameBench);
BENCHMARK(BM_Sor)->Apply(frameBench);
BENCHMARK(BM_SorPcl)->Apply(frameBench);
BENCHMARK(BM_VoxelGrid)->Apply(frameBench);
BENCHMARK(BM_Features)->Apply(frameBench);
BENCHMARK(BM_FeaturesSeparateSearches)->Apply(frameBench);
BENCHMARK(BM_Score)->Apply(frameBench);
BENCHMARK(BM_ScoreDouble)->Apply(frameBench);
BENCHMARK(BM_Write)->Apply(frameBench);

}  // namespace

int main(int argc, char** argv) {
  auto& f = fixture();
  std::printf(
      "capture: %zu points read, %zu after SOR and the voxel grid; model: %zu support "
      "vectors\n",
      f.input.size(), f.voxelled.size(), f.model.supportVectors());
  const int rc = bench::runWithRatios(argc, argv,
                                      {{"BM_Frame", "BM_FrameReference"},
                                       {"BM_Sor", "BM_SorPcl"},
                                       {"BM_Features", "BM_FeaturesSeparateSearches"},
                                       {"BM_Score", "BM_ScoreDouble"}});
  std::filesystem::remove(f.out);
  return rc;
}
