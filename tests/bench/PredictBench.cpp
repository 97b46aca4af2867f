// Prediction speed: the batched predictor against a loop over libsvm's svm_predict_values, on
// the same paper-config model (RBF, gamma 0.01, >= 12,000 support vectors), the same points and
// in the same run. The paper: 40 s for 6,094 points (one process). Goal: >= 30x threads-equal.
//
// Headline ratios compare like with like: one thread against one thread, and all threads
// against the libsvm loop parallelised over the points with OpenMP on as many threads (the
// paper's "4x with 4 processes"). The reference runs are repeated (median of 3, or 2 for 100k).
//
//   ./build/tests/bench/peduncle_bench_predict
//
// The model's support vectors and the points are drawn around the same feature clusters with
// paper-config magnitudes (H in degrees, S and V in 0..1, FPFH blocks summing to 100), so the
// kernel values are spread as in a trained model; the cost depends only on the counts.
//
// Kernels: the default ("avx512-f32", float32, 16 lanes, where the CPU has AVX-512F; else
// "avx2-f32", 8 lanes) against "avx2-f32" (BM_Avx2F32...) and "avx2" (double, 4 lanes) in the
// same run, besides libsvm. GFLOP/s counts the dot products' 2 x 36 flops per point and support
// vector (the exp and the rest not counted), against the machine's limit printed at the start:
// cores x FMA pipes x lanes x 2 flops x clock.

#include <omp.h>

#include <fstream>
#include <random>
#include <string>

#include "RatioReporter.h"
#include "SyntheticModel.h"
#include "peduncle/core/detector/BatchPredictor.h"

using namespace peduncle;

namespace {

constexpr int kSupportVectors = 12500;

struct Fixture {
  test::FeatureClusters clusters{60};
  core::Model model;
  core::FeatureMatrix small, large;
  Fixture() {
    auto m =
        core::Model::fromLibsvmText(test::syntheticRbfModel(clusters, kSupportVectors, 0.01, 100.0),
                                    core::FeatureConfig{}, core::SvmParams{});
    if (!m.ok())
      std::abort();
    model = std::move(m).value();
    small = rows(6094, 1);
    large = rows(100000, 2);
  }
  core::FeatureMatrix rows(Eigen::Index n, uint32_t seed) const {
    std::mt19937 rng(seed);
    core::FeatureMatrix f;
    f.values.resize(n, 36);
    for (Eigen::Index i = 0; i < n; ++i) {
      const auto x = clusters.sample(rng() % clusters.centres.size(), 2.0, rng);
      for (int k = 0; k < 36; ++k)
        f.values(i, k) = x[k];
    }
    return f;
  }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

/// libsvm's svm_predict_values per point; with `threads` > 1 the points are split over OpenMP
/// threads (the model is read-only, so the calls are independent).
void libsvmLoop(benchmark::State& state, const core::FeatureMatrix& rows, int threads) {
  const auto& m = fixture().model;
  const int n = threads > 0 ? threads : omp_get_max_threads();
  for (auto _ : state) {
    double sum = 0;
#pragma omp parallel for num_threads(n) reduction(+ : sum) schedule(dynamic, 64)
    for (Eigen::Index i = 0; i < rows.rows(); ++i)
      sum += m.decisionLibsvm(rows.values.row(i).data());
    benchmark::DoNotOptimize(sum);
  }
  state.counters["points/s"] =
      benchmark::Counter(double(rows.rows()), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["threads"] = n;
}

enum class Path { Fastest, Avx2F32, Double };

void batched(benchmark::State& state, const core::FeatureMatrix& rows, int threads,
             Path path = Path::Fastest) {
  core::BatchPredictor p(fixture().model);
  p.setThreads(threads);
  if (path == Path::Double)
    p.useDoubleKernel();
  if (path == Path::Avx2F32)
    p.useAvx2Kernel();
  for (auto _ : state)
    benchmark::DoNotOptimize(p.decision(rows));
  state.SetLabel(p.path());
  state.counters["points/s"] =
      benchmark::Counter(double(rows.rows()), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["GFLOP/s"] = benchmark::Counter(
      2.0 * 36 * double(rows.rows()) * double(fixture().model.supportVectors()) * 1e-9,
      benchmark::Counter::kIsIterationInvariantRate);
  state.counters["threads"] = threads > 0 ? threads : omp_get_max_threads();
}

/// The clock the CPU reports (MHz in /proc/cpuinfo, else 0).
double cpuMhz() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("cpu MHz", 0) == 0)
      return std::stod(line.substr(line.find(':') + 1));
  return 0;
}

void BM_Libsvm6094OneCore(benchmark::State& s) {
  libsvmLoop(s, fixture().small, 1);
}
void BM_Libsvm6094AllCores(benchmark::State& s) {
  libsvmLoop(s, fixture().small, 0);
}
void BM_Libsvm100kOneCore(benchmark::State& s) {
  libsvmLoop(s, fixture().large, 1);
}
void BM_Libsvm100kAllCores(benchmark::State& s) {
  libsvmLoop(s, fixture().large, 0);
}
void BM_Batched6094AllCores(benchmark::State& s) {
  batched(s, fixture().small, 0);
}
void BM_Batched100kAllCores(benchmark::State& s) {
  batched(s, fixture().large, 0);
}
void BM_Batched6094OneCore(benchmark::State& s) {
  batched(s, fixture().small, 1);
}
void BM_Double6094AllCores(benchmark::State& s) {
  batched(s, fixture().small, 0, Path::Double);
}
void BM_Double6094OneCore(benchmark::State& s) {
  batched(s, fixture().small, 1, Path::Double);
}
void BM_Avx2F326094AllCores(benchmark::State& s) {
  batched(s, fixture().small, 0, Path::Avx2F32);
}
void BM_Avx2F326094OneCore(benchmark::State& s) {
  batched(s, fixture().small, 1, Path::Avx2F32);
}
void BM_Batched100kOneCore(benchmark::State& s) {
  batched(s, fixture().large, 1);
}

// The references are slow (seconds to a minute each): one iteration, repeated, median kept.
BENCHMARK(BM_Libsvm6094OneCore)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->Repetitions(3)
    ->ReportAggregatesOnly(true)
    ->UseRealTime();
BENCHMARK(BM_Libsvm6094AllCores)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->Repetitions(3)
    ->ReportAggregatesOnly(true)
    ->UseRealTime();
BENCHMARK(BM_Batched6094OneCore)->Unit(benchmark::kMillisecond)->MinTime(1.0)->UseRealTime();
BENCHMARK(BM_Batched6094AllCores)->Unit(benchmark::kMillisecond)->MinTime(1.0)->UseRealTime();
BENCHMARK(BM_Double6094OneCore)->Unit(benchmark::kMillisecond)->MinTime(1.0)->UseRealTime();
BENCHMARK(BM_Double6094AllCores)->Unit(benchmark::kMillisecond)->MinTime(1.0)->UseRealTime();
BENCHMARK(BM_Avx2F326094OneCore)->Unit(benchmark::kMillisecond)->MinTime(1.0)->UseRealTime();
BENCHMARK(BM_Avx2F326094AllCores)->Unit(benchmark::kMillisecond)->MinTime(1.0)->UseRealTime();
BENCHMARK(BM_Libsvm100kOneCore)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->Repetitions(2)
    ->ReportAggregatesOnly(true)
    ->UseRealTime();
BENCHMARK(BM_Libsvm100kAllCores)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->Repetitions(2)
    ->ReportAggregatesOnly(true)
    ->UseRealTime();
BENCHMARK(BM_Batched100kOneCore)->Unit(benchmark::kMillisecond)->Iterations(2)->UseRealTime();
BENCHMARK(BM_Batched100kAllCores)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  std::printf("model: %zu support vectors, %d features, RBF gamma 0.01\n",
              fixture().model.supportVectors(), fixture().model.dimension());
  // Two FMA pipes a core, 8 float lanes each with AVX2 (Zen 2, Haswell and later), 16 with
  // AVX-512 where the pipes are 512 bits wide (Zen 5 server parts, Intel's with two FMA units;
  // Zen 4 splits a 512-bit FMA in two, so its limit is the AVX2 one).
  const double ghz = cpuMhz() / 1000.0;
  const int cores = omp_get_max_threads();
  // The limit of the kernel that runs: the predictor's own choice, not a second CPU check.
  const bool avx512 = std::string(core::BatchPredictor(fixture().model).path()) == "avx512-f32";
  const int lanes = avx512 ? 16 : 8;
  std::printf(
      "arithmetic limit (float32 %s FMA): %d cores x 2 pipes x %d lanes x 2 flops x "
      "%.3f GHz = %.1f GFLOP/s (AVX2: %.1f)\n",
      avx512 ? "AVX-512" : "AVX2", cores, lanes, ghz, cores * 2 * lanes * 2 * ghz,
      cores * 2 * 8 * 2 * ghz);
  // Threads-equal pairs only: one core against one core, all against all.
  return bench::runWithRatios(argc, argv,
                              {{"BM_Batched6094OneCore", "BM_Libsvm6094OneCore"},
                               {"BM_Batched6094AllCores", "BM_Libsvm6094AllCores"},
                               {"BM_Batched6094OneCore", "BM_Double6094OneCore"},
                               {"BM_Batched6094AllCores", "BM_Double6094AllCores"},
                               {"BM_Batched6094OneCore", "BM_Avx2F326094OneCore"},
                               {"BM_Batched6094AllCores", "BM_Avx2F326094AllCores"},
                               {"BM_Batched100kOneCore", "BM_Libsvm100kOneCore"},
                               {"BM_Batched100kAllCores", "BM_Libsvm100kAllCores"}});
}
