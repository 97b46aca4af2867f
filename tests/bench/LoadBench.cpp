// Loading a 2M-point binary PLY and PCD: peduncle_core's reader against PCL's loadPLYFile /
// loadPCDFile into PointXYZRGB, on the same files in the same run. Goal: ratio <= 1.3.
//
//   ./build/tests/bench/peduncle_bench_load [--benchmark_repetitions=3]

#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include "RatioReporter.h"
#include "TestSupport.h"
#include "peduncle/core/io/CloudIO.h"

using namespace peduncle;

namespace {

constexpr std::size_t kPoints = 2'000'000;

struct Files {
  test::TempDir dir;
  std::string ply = dir.file("bench.ply");
  std::string pcd = dir.file("bench.pcd");
  std::string pcdCompressed = dir.file("bench_compressed.pcd");
  Files() {
    const auto cloud = test::makeCloud(kPoints, false);
    core::WriteOptions compressed;
    compressed.pcdEncoding = core::PcdEncoding::BinaryCompressed;
    if (!core::writeCloud(ply, cloud).ok() || !core::writeCloud(pcd, cloud).ok() ||
        !core::writeCloud(pcdCompressed, cloud, compressed).ok())
      std::abort();
  }
};

const Files& files() {
  static const Files f;
  return f;
}

void ours(benchmark::State& state, const std::string& path) {
  for (auto _ : state) {
    auto r = core::readCloud(path);
    if (!r.ok() || r.value().cloud.size() != kPoints)
      state.SkipWithError("load failed");
    benchmark::DoNotOptimize(r);
  }
  state.counters["points/s"] =
      benchmark::Counter(double(kPoints), benchmark::Counter::kIsIterationInvariantRate);
}

void BM_OursPly(benchmark::State& s) {
  ours(s, files().ply);
}
void BM_OursPcd(benchmark::State& s) {
  ours(s, files().pcd);
}
void BM_OursPcdCompressed(benchmark::State& s) {
  ours(s, files().pcdCompressed);
}

void BM_PclPly(benchmark::State& state) {
  for (auto _ : state) {
    pcl::PointCloud<pcl::PointXYZRGB> cloud;
    if (pcl::io::loadPLYFile(files().ply, cloud) != 0 || cloud.size() != kPoints)
      state.SkipWithError("PCL load failed");
    benchmark::DoNotOptimize(cloud);
  }
  state.counters["points/s"] =
      benchmark::Counter(double(kPoints), benchmark::Counter::kIsIterationInvariantRate);
}

void pclPcd(benchmark::State& state, const std::string& path) {
  for (auto _ : state) {
    pcl::PointCloud<pcl::PointXYZRGB> cloud;
    if (pcl::io::loadPCDFile(path, cloud) != 0 || cloud.size() != kPoints)
      state.SkipWithError("PCL load failed");
    benchmark::DoNotOptimize(cloud);
  }
  state.counters["points/s"] =
      benchmark::Counter(double(kPoints), benchmark::Counter::kIsIterationInvariantRate);
}
void BM_PclPcd(benchmark::State& s) {
  pclPcd(s, files().pcd);
}
void BM_PclPcdCompressed(benchmark::State& s) {
  pclPcd(s, files().pcdCompressed);
}

BENCHMARK(BM_OursPly)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_PclPly)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_OursPcd)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_PclPcd)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_OursPcdCompressed)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_PclPcdCompressed)->Unit(benchmark::kMillisecond)->MinTime(2.0);

}  // namespace

int main(int argc, char** argv) {
  files();  // write the inputs before timing anything
  return bench::runWithRatios(argc, argv,
                              {{"BM_OursPly", "BM_PclPly"},
                               {"BM_OursPcd", "BM_PclPcd"},
                               {"BM_OursPcdCompressed", "BM_PclPcdCompressed"}});
}
