// Feature throughput: normals + FPFH-33 + HSV (the paper's features) on the points left after a
// 3 mm voxel grid of the real 640x480 capture in tests/data (about 100K). Reports points/s.
//
//   ./build/tests/bench/peduncle_bench_features

#include "RatioReporter.h"
#include "TestSupport.h"
#include "peduncle/core/features/Features.h"
#include "peduncle/core/features/Preprocess.h"
#include "peduncle/core/io/CloudIO.h"

using namespace peduncle;

namespace {

const core::LabeledCloud& cloud100k() {
  static const core::LabeledCloud cloud = [] {
    auto c = core::readCloud(test::dataFile("milk_cartoon_all_small_clorox.pcd"));
    if (!c.ok())
      std::abort();
    return core::voxelGrid(c.value().cloud, 0.003).value().cloud;
  }();
  return cloud;
}

void features(benchmark::State& state, const char* list) {
  const auto& c = cloud100k();
  auto cfg = core::FeatureConfig::fromList(list).value();
  for (auto _ : state) {
    auto f = core::computeFeatures(c, cfg);
    if (!f.ok())
      state.SkipWithError("features failed");
    benchmark::DoNotOptimize(f);
  }
  state.counters["points"] = double(c.size());
  state.counters["points/s"] =
      benchmark::Counter(double(c.size()), benchmark::Counter::kIsIterationInvariantRate);
}

void BM_HsvFpfh(benchmark::State& s) {
  features(s, "hsv,fpfh");
}
void BM_HsvOnly(benchmark::State& s) {
  features(s, "hsv");
}
BENCHMARK(BM_HsvFpfh)->Unit(benchmark::kMillisecond)->MinTime(3.0)->UseRealTime();
BENCHMARK(BM_HsvOnly)->Unit(benchmark::kMillisecond)->MinTime(1.0)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  std::printf("cloud: %zu points after a 3 mm voxel grid\n", cloud100k().size());
  return bench::runWithRatios(argc, argv, {});
}
