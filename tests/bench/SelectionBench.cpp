// Labelling-tool selection on a 1M-point cloud (issue 6's goal: <= 10 ms per brush move):
// projecting the cloud once per camera pose, and one brush query with the visibility test.
// Issue 12: the same on two surfaces 10 cm apart (a front sampled at 1.7 mm, a dense back),
// with each point splatted by its surface spacing (ours) against the point-size splat of
// before (the reference); a depth min-filter of the z-buffer at one radius for comparison, and
// the spacing itself (once per cloud).
//
//   ./build/tests/bench/peduncle_bench_selection

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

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

/// 1M points: a 30 x 30 cm front surface sampled at 1.7 mm at z = 0.4 m and a 40 x 40 cm back
/// surface 10 cm behind it holding the rest.
const std::vector<Eigen::Vector3f>& twoSurfaces() {
  static const auto points = [] {
    std::vector<Eigen::Vector3f> p;
    for (float x = -0.15f; x <= 0.15f; x += 0.0017f)
      for (float y = -0.15f; y <= 0.15f; y += 0.0017f)
        p.emplace_back(x, y, 0.4f);
    const std::size_t back = 1'000'000 - p.size();
    const auto side = static_cast<std::size_t>(std::sqrt(double(back)));
    for (std::size_t k = 0; k < back; ++k)
      p.emplace_back(-0.2f + 0.4f * float(k % side) / float(side),
                     -0.2f + 0.4f * float(k / side) / float(side), 0.5f);
    return p;
  }();
  return points;
}

const std::vector<float>& twoSurfacesSpacing() {
  static const auto spacing = core::ScreenSelector::surfaceSpacing(twoSurfaces());
  return spacing;
}

void setTwoSurfaces(core::ScreenSelector& s, bool spaced) {
  if (spaced)
    s.setSpacing(twoSurfacesSpacing());
  s.setView(twoSurfaces(), test::sensorViewProjection(1280, 960), 1280, 960, 1, 0.01f);
}

void BM_SurfaceSpacing1M(benchmark::State& state) {
  for (auto _ : state)
    benchmark::DoNotOptimize(core::ScreenSelector::surfaceSpacing(twoSurfaces()).data());
}

void BM_SetViewSurfaces1M(benchmark::State& state, bool spaced) {
  if (spaced)
    twoSurfacesSpacing();
  core::ScreenSelector s;
  for (auto _ : state)
    setTwoSurfaces(s, spaced);
}

void BM_BrushSurfaces1M(benchmark::State& state, bool spaced) {
  core::ScreenSelector s;
  setTwoSurfaces(s, spaced);
  std::size_t selected = 0;
  float x = 500;
  for (auto _ : state) {
    selected = s.selectCircle(x, 480, 25).size();
    x = x > 800 ? 500 : x + 3;
    benchmark::DoNotOptimize(selected);
  }
  state.counters["selected"] = double(selected);
}

/// The alternative: a min-filter of the 1280 x 960 z-buffer over a (2r+1)^2 square, separable,
/// at one radius for the whole view (r = 3: the 1.7 mm front's gaps at 0.4 m).
void BM_DepthMinFilter(benchmark::State& state, int r) {
  const int w = 1280, h = 960;
  std::vector<float> depth(std::size_t(w) * h), tmp(depth.size());
  for (std::size_t i = 0; i < depth.size(); ++i)
    depth[i] = (i * 2654435761u) % 7 == 0 ? 0.4f : std::numeric_limits<float>::infinity();
  // One pass: the minimum over 2r+1 pixels along x (step 1) or y (step w), from `in` to `out`.
  auto pass = [&](const std::vector<float>& in, std::vector<float>& out, bool alongY) {
    const int n = alongY ? h : w;
    const std::size_t step = alongY ? std::size_t(w) : 1;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const int at = alongY ? y : x;
        const std::size_t here = std::size_t(y) * w + x;
        float m = std::numeric_limits<float>::infinity();
        for (int k = std::max(0, at - r); k <= std::min(n - 1, at + r); ++k)
          m = std::min(m, in[here + (std::ptrdiff_t(k) - at) * std::ptrdiff_t(step)]);
        out[here] = m;
      }
  };
  for (auto _ : state) {
    pass(depth, tmp, false);
    pass(tmp, depth, true);
    benchmark::DoNotOptimize(depth.data());
  }
}

BENCHMARK(BM_SurfaceSpacing1M)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK_CAPTURE(BM_SetViewSurfaces1M, pointSize, false)
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);
BENCHMARK_CAPTURE(BM_SetViewSurfaces1M, spacing, true)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK_CAPTURE(BM_BrushSurfaces1M, pointSize, false)
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(1.0);
BENCHMARK_CAPTURE(BM_BrushSurfaces1M, spacing, true)->Unit(benchmark::kMicrosecond)->MinTime(1.0);
BENCHMARK_CAPTURE(BM_DepthMinFilter, r3, 3)->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(BM_SetView1M)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_BrushQuery1M)->Unit(benchmark::kMicrosecond)->MinTime(1.0);

}  // namespace

int main(int argc, char** argv) {
  return bench::runWithRatios(argc, argv,
                              {{"BM_SetViewSurfaces1M/spacing", "BM_SetViewSurfaces1M/pointSize"},
                               {"BM_BrushSurfaces1M/spacing", "BM_BrushSurfaces1M/pointSize"},
                               {"BM_DepthMinFilter/r3", "BM_SetViewSurfaces1M/pointSize"}});
}
