#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "peduncle/core/base/Error.h"
#include "peduncle/core/cloud/LabelSchema.h"
#include "peduncle/core/features/Features.h"
#include "peduncle/core/features/Preprocess.h"

struct svm_model;

namespace peduncle::core {

enum class Kernel { Linear, Poly, Rbf, Sigmoid };
const char* kernelName(Kernel kernel);
Result<Kernel> kernelFromName(const std::string& name);

/// C-SVC parameters (libsvm). The paper's: RBF, gamma 0.01, C 100.
struct SvmParams {
  Kernel kernel = Kernel::Rbf;
  double gamma = 0.01;
  double C = 100.0;
  int degree = 3;
  double coef0 = 0.0;
  bool balance = false;      ///< class weights n/(2 n_class), as scikit-learn's "balanced"
  bool probability = false;  ///< Platt scaling (libsvm -b 1)
  double cacheMb = 256.0;
  double eps = 1e-3;
};

/// Per-feature standardisation learnt on the training points: x' = (x - mean) / scale.
struct Scaling {
  std::vector<float> mean, scale;
  bool enabled() const { return !mean.empty(); }
};

/// Where a model came from and how it did when it was trained; stored in the model file.
struct TrainingInfo {
  std::vector<std::string> clouds;
  std::size_t points = 0;     ///< labelled points used for fitting
  std::size_t positives = 0;  ///< peduncle points among them
  std::size_t available = 0;  ///< labelled points before --max-samples
  std::size_t maxSamples = 0;
  uint32_t seed = 1;
  double seconds = 0;
  double trainAucPr = -1;  ///< on the fitting points, -1 when not computed
  double trainAveragePrecision = -1;
};

/// A trained detector: the preprocessing and features it expects, the scaling, and the libsvm
/// model. One versioned file: a magic line, a one-line JSON header, then libsvm's own text model
/// (size and checksum recorded in the header).
class Model {
 public:
  static constexpr int kFormatVersion = 1;

  Model();
  ~Model();
  Model(Model&&) noexcept;
  Model& operator=(Model&&) noexcept;
  Model(const Model&) = delete;
  Model& operator=(const Model&) = delete;

  FeatureConfig features;
  PreprocessConfig preprocess;
  Scaling scaling;
  SvmParams params;
  TrainingInfo training;
  /// The class positive decision values mean: peduncle (2) for the detector, pepper (1) for a
  /// fruit finder (`train --target pepper`).
  uint32_t positiveLabel = 2;
  /// The classes trained as negative and the ones skipped (`--ignore`), recorded in the model
  /// file so that evaluate scores the same classes; empty negatives = the paper's other classes.
  std::vector<uint32_t> negativeLabels;
  std::vector<uint32_t> ignoredLabels;
  /// Class names of a dataset's own schema (empty: the paper's).
  std::map<uint32_t, std::string> labelNames;
  ClassRoles roles() const { return ClassRoles::of(positiveLabel, negativeLabels, ignoredLabels); }
  /// The name of a class id as the model knows it (its schema's, else the paper's, else the id).
  std::string className(uint32_t id) const;

  const svm_model* svm() const { return m_svm; }
  std::size_t supportVectors() const;
  int dimension() const { return features.dimension(); }
  /// libsvm's decision value oriented so that positive means the positive class.
  double orientation() const { return m_orientation; }

  /// Reference prediction through libsvm's svm_predict_values for one (unscaled) row.
  double decisionLibsvm(const float* row) const;
  /// True when the model carries Platt's sigmoid (trained with SvmParams::probability).
  bool hasProbabilities() const;
  /// Platt's probability that one (unscaled) row is peduncle, through libsvm's
  /// svm_predict_probability; NaN when the model has no probabilities.
  double peduncleProbability(const float* row) const;

  Status save(const std::string& path) const;
  static Result<Model> load(const std::string& path);

  /// Builds a model from libsvm's text format (tests, benchmarks, importers).
  static Result<Model> fromLibsvmText(const std::string& text, const FeatureConfig& features,
                                      const SvmParams& params);
  const std::string& libsvmText() const { return m_libsvmText; }

 private:
  Status adopt(std::string libsvmText);

  svm_model* m_svm = nullptr;
  std::string m_libsvmText;
  double m_orientation = 1.0;
};

}  // namespace peduncle::core
