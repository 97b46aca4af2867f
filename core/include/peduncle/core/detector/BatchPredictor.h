#pragma once

#include <cstddef>
#include <vector>

#include "peduncle/core/detector/Model.h"
#include "peduncle/core/features/Features.h"

namespace peduncle::core {

/// Scores many points at once. RBF: blocked |x|^2 + |s|^2 - 2 x.s with a vectorised exp, on all
/// cores: in float32 with AVX-512F or AVX2+FMA when the CPU has them (the support vectors in
/// compact groups, each stored relative to its own centre so float's rounding stays far below
/// libsvm's tolerance; the weighted sum in double), else in double (portable). Linear: one dot
/// product with the folded weight vector. Other kernels fall back to libsvm's svm_predict_values
/// per point (in parallel). Scores are libsvm's decision values, positive = peduncle.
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
  /// "avx512-f32", "avx2-f32", "avx2", "generic", "linear" or "libsvm".
  const char* path() const;
  /// Limit the threads used (0 = all cores).
  void setThreads(int threads) { m_threads = threads; }
  /// Use the portable double RBF kernel even where AVX2+FMA is available (tests, comparisons).
  void usePortableKernel() { m_rbf = RbfKernel::Generic; }
  /// Use the double AVX2+FMA kernel instead of the float32 one (where the CPU has AVX2+FMA).
  void useDoubleKernel();
  /// Use the float32 AVX2 kernel instead of the AVX-512 one (where the CPU has AVX-512F).
  void useAvx2Kernel();

 private:
  enum class Kind { Rbf, Linear, Libsvm };
  enum class RbfKernel { Avx512F32, Avx2F32, Avx2, Generic };
  /// One compact group of support vectors for the float32 kernel.
  struct SvGroup {
    std::size_t first = 0;   ///< offset into m_groupNorm / m_groupCoef (x dim into m_groupSvT)
    int count = 0;           ///< padded to the kernel's tile
    std::size_t centre = 0;  ///< offset into m_groupCentre
  };
  void buildGroups(const std::vector<double>& dense);
  const Model& m_model;
  Kind m_kind = Kind::Libsvm;
  int m_dim = 0;
  int m_threads = 0;
  double m_gamma = 0, m_rho = 0, m_orientation = 1;
  std::size_t m_svCount = 0, m_svPadded = 0;
  std::vector<double> m_svT, m_svNorm, m_coef;  // RBF
  std::vector<double> m_weights;                // linear
  std::vector<SvGroup> m_groups;                // RBF, float32
  std::vector<float> m_groupSvT, m_groupNorm;
  std::vector<double> m_groupCoef, m_groupCentre;
  RbfKernel m_rbf = RbfKernel::Generic;
};

}  // namespace peduncle::core
