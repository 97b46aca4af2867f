#pragma once

#include <cstddef>
#include <vector>

#include "peduncle/core/detector/Model.h"
#include "peduncle/core/features/Features.h"

namespace peduncle::core {

/// Scores many points at once. RBF: blocked |x|^2 + |s|^2 - 2 x.s in double precision with a
/// vectorised exp (AVX2+FMA when the CPU has them), on all cores; linear: one dot product with
/// the folded weight vector. Other kernels fall back to libsvm's svm_predict_values per point
/// (in parallel). Scores are libsvm's decision values, positive = peduncle.
class BatchPredictor {
 public:
  explicit BatchPredictor(const Model& model);

  /// One score per row of `features` (unscaled; the model's scaling is applied here).
  std::vector<float> decision(const FeatureMatrix& features, Progress* progress = nullptr) const;
  /// Rows given as a row-major float array of `count` x dimension.
  std::vector<double> decision(const float* rows, std::size_t count,
                               Progress* progress = nullptr) const;

  /// False when the kernel has no batched path (poly, sigmoid).
  bool batched() const { return m_kind != Kind::Libsvm; }
  /// "avx2", "generic", "linear" or "libsvm".
  const char* path() const;
  /// Limit the threads used (0 = all cores).
  void setThreads(int threads) { m_threads = threads; }
  /// Use the portable RBF kernel even where AVX2+FMA is available (tests, comparisons).
  void usePortableKernel() { m_avx2 = false; }

 private:
  enum class Kind { Rbf, Linear, Libsvm };
  const Model& m_model;
  Kind m_kind = Kind::Libsvm;
  int m_dim = 0;
  int m_threads = 0;
  double m_gamma = 0, m_rho = 0, m_orientation = 1;
  std::size_t m_svCount = 0, m_svPadded = 0;
  std::vector<double> m_svT, m_svNorm, m_coef;  // RBF
  std::vector<double> m_weights;                // linear
  bool m_avx2 = false;
};

}  // namespace peduncle::core
