#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "peduncle/core/base/Error.h"
#include "peduncle/core/base/Progress.h"
#include "peduncle/core/features/Features.h"

namespace peduncle::core {

/// Labelled feature rows one cloud gives the assist model: a bounded sample of its labelled
/// points (pepper, peduncle, other), so a session of many clouds trains on a bounded set.
struct LabelledRows {
  Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> values;
  std::vector<uint32_t> labels;
  std::size_t rows() const { return labels.size(); }
};

/// At most `maxPerClass` rows of each class among `classes` whose label in `labels` (one per
/// row of `features`) is that class, evenly spaced through the cloud's order (deterministic).
LabelledRows sampleLabelledRows(const FeatureMatrix& features, const std::vector<uint32_t>& labels,
                                const std::vector<uint32_t>& classes, std::size_t maxPerClass);

struct ProposerOptions {
  /// The features the assist model works on: the paper's HSV + FPFH-33 with the context
  /// columns (position against the fruit fitted in the cloud). Trained on one synthetic pepper
  /// and proposed on another (tests/core/detector/ClassProposerTest.cpp), a grid of gamma
  /// {0.005, 0.02, 0.1, 0.5} x C {1, 10, 100} with and without context gave the best pepper and
  /// other recall (0.95, 0.95) at gamma 0.005, C 10 with context, with 93 support vectors;
  /// without context 0.92 and 0.89. The peduncle does not carry across clouds (0.17).
  static FeatureConfig features();
  /// RBF on standardised features.
  double gamma = 0.005;
  double C = 10.0;
  /// Rows fitted per class at most (bounds the support vectors and so the scoring cost).
  std::size_t maxPerClass = 300;
};

/// The assist dock's model: a multi-class C-SVC (libsvm, RBF, one-vs-one) over the classes
/// that have labelled rows, trained on labelled rows of the open cloud and of earlier clouds,
/// proposing a class for any feature row. Standardised with the training rows' mean and
/// deviation. Scoring is libsvm's decision rule evaluated in blocks with Eigen (kernel values
/// from one matrix product per block), the same votes as svm_predict.
///
/// Threads: immutable after train(); propose() may run concurrently.
class ClassProposer {
 public:
  /// Fits the model on the rows of `sets` (null entries skipped). Needs rows of at least two
  /// classes (Invalid otherwise, with a message for a person); cancelled through `progress`
  /// before and after the fit (the fit itself is short: its rows are bounded).
  static Result<ClassProposer> train(const std::vector<const LabelledRows*>& sets,
                                     const ProposerOptions& options = {},
                                     Progress* progress = nullptr);
  /// The class proposed for each of `rows` of `features` (every row when `rows` is empty), in
  /// the order given. `features` must have the trained dimension (empty result otherwise).
  std::vector<uint32_t> propose(const FeatureMatrix& features, const std::vector<uint32_t>& rows,
                                Progress* progress = nullptr) const;
  /// The same with libsvm's own svm_predict, one row at a time (the reference benchmarks and
  /// tests compare against).
  std::vector<uint32_t> proposeWithLibsvm(const FeatureMatrix& features,
                                          const std::vector<uint32_t>& rows) const;
  std::size_t supportVectors() const;
  std::size_t trainRows() const { return m_trainRows; }
  const std::vector<uint32_t>& classes() const { return m_classes; }
  int dimension() const { return int(m_mean.size()); }

 private:
  struct Svm;
  std::shared_ptr<const Svm> m_svm;
  std::vector<uint32_t> m_classes;  ///< libsvm's class order
  std::vector<float> m_mean, m_scale;
  std::size_t m_trainRows = 0;
};

}  // namespace peduncle::core
