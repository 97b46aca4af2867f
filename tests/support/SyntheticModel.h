#pragma once

// Synthetic feature rows and libsvm models with realistic paper-config magnitudes (H in
// degrees, S and V in 0..1, three FPFH blocks summing to 100), for tests and benchmarks.

#include <cstdio>
#include <random>
#include <string>
#include <vector>

namespace peduncle::test {

struct FeatureClusters {
  std::vector<std::vector<double>> centres;
  explicit FeatureClusters(int count, uint32_t seed = 17) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int c = 0; c < count; ++c) {
      std::vector<double> x(36);
      x[0] = 360.0 * u(rng);
      x[1] = u(rng);
      x[2] = u(rng);
      for (int b = 0; b < 3; ++b) {
        double sum = 0;
        for (int k = 0; k < 11; ++k)
          sum += (x[3 + 11 * b + k] = std::pow(u(rng), 3.0));
        for (int k = 0; k < 11; ++k)
          x[3 + 11 * b + k] *= 100.0 / sum;
      }
      centres.push_back(x);
    }
  }
  /// A row near centre `c`: per-value noise of `sigma` (hue wraps, values clamp at 0).
  std::vector<float> sample(std::size_t c, double sigma, std::mt19937& rng) const {
    std::normal_distribution<double> g(0.0, sigma);
    std::vector<float> x(36);
    for (int k = 0; k < 36; ++k) {
      double v = centres[c][k] + g(rng) * (k == 1 || k == 2 ? 0.01 : 1.0);
      if (k == 0)
        v = std::fmod(v + 360.0, 360.0);
      x[k] = static_cast<float>(std::max(0.0, v));
    }
    return x;
  }
};

/// A C-SVC model in libsvm's text format with `svCount` support vectors drawn around the
/// clusters and dual coefficients in [-C, C] (most at the bound, as in a noisy problem).
inline std::string syntheticRbfModel(const FeatureClusters& clusters, int svCount, double gamma,
                                     double C, uint32_t seed = 23) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int positives = svCount / 3;
  std::string text = "svm_type c_svc\nkernel_type rbf\ngamma " + std::to_string(gamma) +
                     "\nnr_class 2\ntotal_sv " + std::to_string(svCount) +
                     "\nrho 0.731\nlabel 1 -1\nnr_sv " + std::to_string(positives) + " " +
                     std::to_string(svCount - positives) + "\nSV\n";
  char buf[64];
  for (int j = 0; j < svCount; ++j) {
    const double magnitude = u(rng) < 0.7 ? C : C * u(rng);
    std::snprintf(buf, sizeof(buf), "%.17g ", j < positives ? magnitude : -magnitude);
    text += buf;
    const auto row =
        clusters.sample(static_cast<std::size_t>(rng() % clusters.centres.size()), 1.5, rng);
    for (int k = 0; k < 36; ++k) {
      if (row[k] == 0.0f)
        continue;
      std::snprintf(buf, sizeof(buf), "%d:%.9g ", k + 1, row[k]);
      text += buf;
    }
    text += "\n";
  }
  return text;
}

}  // namespace peduncle::test
