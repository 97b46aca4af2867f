// Labelling-tool selection on a 1M-point cloud (issue 6's goal: <= 10 ms per brush move):
// projecting the cloud once per camera pose, and one brush query with the visibility test.
//
//   ./build/tests/bench/peduncle_bench_selection

#include <Eigen/Geometry>

#include "RatioReporter.h"
#include "TestSupport.h"
#include "peduncle/core/ScreenSelector.h"

using namespace peduncle;

namespace {

Eigen::Matrix4f sensorViewProjection(int width, int height) {
  const float f = 1.0f / std::tan(0.5f * 45.0f * 3.14159265f / 180.0f);
  const float aspect = float(width) / float(height), n = 0.01f, fa = 10.0f;
  Eigen::Matrix4f proj = Eigen::Matrix4f::Zero();
  proj(0, 0) = f / aspect;
  proj(1, 1) = f;
  proj(2, 2) = (fa + n) / (n - fa);
  proj(2, 3) = 2 * fa * n / (n - fa);
  proj(3, 2) = -1;
  Eigen::Matrix4f view = Eigen::Matrix4f::Identity();
  view(1, 1) = -1;
  view(2, 2) = -1;
  return proj * view;
}

const std::vector<Eigen::Vector3f>& million() {
  static const auto points = test::makeCloud(1'000'000, false).positions();
  return points;
}

void BM_SetView1M(benchmark::State& state) {
  core::ScreenSelector s;
  for (auto _ : state)
    s.setView(million(), sensorViewProjection(1280, 960), 1280, 960, 1, 0.01f);
}

void BM_BrushQuery1M(benchmark::State& state) {
  core::ScreenSelector s;
  s.setView(million(), sensorViewProjection(1280, 960), 1280, 960, 1, 0.01f);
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
