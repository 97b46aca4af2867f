// Labelling-tool file and region-grow costs: reading and writing a 1M-point label sidecar
// (goal: well under 0.5 s to read), building a RegionGrower on the two captures in tests/data
// (the GUI runs it on a worker thread; the reference is normal estimation alone) and one grow
// on them (a slider preview).
//
//   ./build/tests/bench/peduncle_bench_labelling

#include <algorithm>
#include <vector>

#include "RatioReporter.h"
#include "TestSupport.h"
#include "peduncle/core/features/GeometryFeatures.h"
#include "peduncle/core/io/CloudIO.h"
#include "peduncle/core/io/LabelSidecar.h"
#include "peduncle/core/label/RegionGrow.h"

using namespace peduncle;

namespace {

const core::LabeledCloud& million() {
  static const auto cloud = test::makeCloud(1'000'000, false);
  return cloud;
}

const char* const kCaptures[] = {"table_scene_mug_stereo_textured.pcd",
                                 "milk_cartoon_all_small_clorox.pcd"};

const core::LabeledCloud& capture(int which) {
  static const auto clouds = [] {
    std::vector<core::LabeledCloud> out;
    for (const char* name : kCaptures) {
      auto c = core::readCloud(test::dataFile(name));
      if (!c)
        throw core::ErrorException(c.error());
      out.push_back(std::move(c.value().cloud));
    }
    return out;
  }();
  return clouds[static_cast<std::size_t>(which)];
}

void BM_WriteSidecar1M(benchmark::State& state) {
  test::TempDir dir;
  for (auto _ : state)
    if (!core::writeSidecar(dir.file("m.labels"), million(), "m.xyz"))
      state.SkipWithError("write failed");
}

void BM_ReadSidecar1M(benchmark::State& state) {
  test::TempDir dir;
  const std::string path = dir.file("m.labels");
  if (!core::writeSidecar(path, million(), "m.xyz")) {
    state.SkipWithError("write failed");
    return;
  }
  for (auto _ : state) {
    auto labels = core::readSidecarFor(path, million());
    if (!labels || labels.value().size() != million().size())
      state.SkipWithError("read failed");
    benchmark::DoNotOptimize(labels);
  }
}

// The reference: normal estimation alone, most of what building a grower costs.
void BM_EstimateNormalsCapture(benchmark::State& state, int which) {
  const auto& cloud = capture(which);
  for (auto _ : state)
    benchmark::DoNotOptimize(core::estimateNormals(cloud, 0.01));
  state.counters["points"] = double(cloud.size());
}

void BM_BuildRegionGrowerCapture(benchmark::State& state, int which) {
  const auto& cloud = capture(which);
  for (auto _ : state) {
    core::RegionGrower grower(cloud, 0.01f);
    benchmark::DoNotOptimize(grower);
  }
  state.counters["points"] = double(cloud.size());
}

void BM_GrowCapture(benchmark::State& state, int which) {
  const auto& cloud = capture(which);
  const core::RegionGrower grower(cloud, 0.01f);
  core::RegionGrowParams params;
  params.neighbourRadius = 0.005f;
  std::size_t reached = 0;
  uint32_t seed = 0;
  for (auto _ : state) {
    // Seeds spread over the cloud, as a user clicking around.
    seed = static_cast<uint32_t>((seed + 7919u * 13u) % cloud.size());
    reached += grower.grow(seed, params).size();
  }
  state.counters["mean reached"] = double(reached) / double(state.iterations());
}

BENCHMARK(BM_WriteSidecar1M)->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(BM_ReadSidecar1M)->Unit(benchmark::kMillisecond)->MinTime(1.0);
// table: tests/data/table_scene_mug_stereo_textured.pcd, milk: milk_cartoon_all_small_clorox.pcd
// (640 x 480 organized, 307,200 points in the file before non-finite ones are dropped).
BENCHMARK_CAPTURE(BM_EstimateNormalsCapture, table, 0)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);
BENCHMARK_CAPTURE(BM_EstimateNormalsCapture, milk, 1)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK_CAPTURE(BM_BuildRegionGrowerCapture, table, 0)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);
BENCHMARK_CAPTURE(BM_BuildRegionGrowerCapture, milk, 1)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);
BENCHMARK_CAPTURE(BM_GrowCapture, table, 0)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK_CAPTURE(BM_GrowCapture, milk, 1)->Unit(benchmark::kMillisecond)->MinTime(2.0);

}  // namespace

int main(int argc, char** argv) {
  return bench::runWithRatios(
      argc, argv,
      {{"BM_BuildRegionGrowerCapture/table", "BM_EstimateNormalsCapture/table"},
       {"BM_BuildRegionGrowerCapture/milk", "BM_EstimateNormalsCapture/milk"}});
}
