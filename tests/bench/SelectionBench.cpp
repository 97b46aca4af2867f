// Labelling-tool selection on a 1M-point cloud (issue 6's goal: <= 10 ms per brush move):
// projecting the cloud once per camera pose, and one brush query with the visibility test.
//
//   ./build/tests/bench/peduncle_bench_selection

#include <Eigen/Geometry>

#include "RatioReporter.h"
#include "SensorCamera.h"
#include "TestSupport.h"
#include "peduncle/core/label/ScreenSelector.h"

using namespace peduncle;

namespace {

const std::vector<Eigen::Vector3f>& million() {
  static const auto points = test::makeCloud(1'000'000, false).positions();
  return points;
}

void BM_SetView1M(benchmark::State& state) {
  core::ScreenSelector s;
  for (auto _ : state)
    s.setView(million(), test::sensorViewProjection(1280, 960), 1280, 960, 1, 0.01f);
}

void BM_BrushQuery1M(benchmark::State& state) {
  core::ScreenSelector s;
  s.setView(million(), test::sensorViewProjection(1280, 960), 1280, 960, 1, 0.01f);
  std::size_t selected = 0;
  float x = 500;
  for (auto _ : state) {
    selected = s.selectCircle(x, 480, 25).size();
    x = x > 800 ? 500 : x + 3;  // a moving brush
    benchmark::DoNotOptimize(selected);
  }
  state.counters["selected"] = double(selected);
}

BENCHMARK(BM_SetView1M)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_BrushQuery1M)->Unit(benchmark::kMicrosecond)->MinTime(1.0);

}  // namespace

int main(int argc, char** argv) {
  return bench::runWithRatios(argc, argv, {});
}
