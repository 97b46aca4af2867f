#pragma once

#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace peduncle::bench {

/// Console output as usual, then "ours / reference" ratios of real time for the named pairs,
/// all measured in this run.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  explicit RatioReporter(std::vector<std::pair<std::string, std::string>> pairs)
      : m_pairs(std::move(pairs)) {}

  void ReportRuns(const std::vector<Run>& runs) override {
    for (const auto& r : runs)
      if (r.run_type == Run::RT_Iteration || r.aggregate_name == "median")
        m_seconds[r.run_name.function_name + r.run_name.args] =
            r.GetAdjustedRealTime() * timeUnitSeconds(r.time_unit);
    ConsoleReporter::ReportRuns(runs);
  }

  void Finalize() override {
    ConsoleReporter::Finalize();
    std::printf("\nratios (ours / reference, real time, same run):\n");
    for (const auto& [ours, reference] : m_pairs) {
      auto a = m_seconds.find(ours), b = m_seconds.find(reference);
      if (a == m_seconds.end() || b == m_seconds.end())
        continue;
      std::printf("  %-40s / %-40s = %.3f\n", ours.c_str(), reference.c_str(),
                  a->second / b->second);
    }
  }

 private:
  static double timeUnitSeconds(benchmark::TimeUnit unit) {
    switch (unit) {
      case benchmark::kNanosecond:
        return 1e-9;
      case benchmark::kMicrosecond:
        return 1e-6;
      case benchmark::kMillisecond:
        return 1e-3;
      default:
        return 1.0;
    }
  }
  std::vector<std::pair<std::string, std::string>> m_pairs;
  std::map<std::string, double> m_seconds;
};

/// Runs the registered benchmarks with a RatioReporter.
inline int runWithRatios(int argc, char** argv,
                         std::vector<std::pair<std::string, std::string>> pairs) {
  benchmark::Initialize(&argc, argv);
  RatioReporter reporter(std::move(pairs));
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}

}  // namespace peduncle::bench
