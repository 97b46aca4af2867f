#pragma once

// Fitting a detector's SVM on labelled feature rows (libsvm C-SVC).

#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "peduncle/core/base/Error.h"
#include "peduncle/core/base/Progress.h"
#include "peduncle/core/cloud/LabelSchema.h"
#include "peduncle/core/detector/Model.h"
#include "peduncle/core/features/Features.h"
#include "peduncle/core/features/Preprocess.h"

namespace peduncle::core {

/// Training options beyond the SVM: which points, how many.
struct TrainOptions {
  SvmParams svm;
  bool standardise = false;
  std::size_t maxSamples = 0;  ///< 0 = all; else stratified subsample with `seed`
  uint32_t seed = 1;
  /// The class the SVM learns to find: peduncle (2, the paper's detector) or, for the cut
  /// pose's fruit finder, pepper (1). Every other labelled class is negative.
  uint32_t positiveLabel = 2;
  /// The classes counted negative (empty: the paper's other classes) and the ones skipped
  /// (`--ignore`); ids of a dataset's own schema.
  std::vector<uint32_t> negativeLabels;
  std::vector<uint32_t> ignoredLabels;
  /// Names of the classes for the model file (empty: the paper schema's names).
  std::map<uint32_t, std::string> labelNames;
  ClassRoles roles() const { return ClassRoles::of(positiveLabel, negativeLabels, ignoredLabels); }
};

/// Training points: labelled only. Positive = `positive` (peduncle, 2, unless told), negative =
/// the other labelled classes (pepper 1, peduncle 2, other plant 3); unlabelled (0) are skipped.
struct TrainingSet {
  std::vector<float> values;  ///< row-major, `dimension` per row
  std::vector<int8_t> y;      ///< +1 positive class, -1 other
  int dimension = 0;
  std::vector<std::string> clouds;
  std::size_t rows() const { return y.size(); }
  /// Appends the labelled rows of one cloud's features.
  void append(const FeatureMatrix& features, const std::vector<uint32_t>& labels,
              const std::string& cloudName = "", uint32_t positive = 2);
  /// The same with the roles of a schema: target positive, negatives negative, the rest skipped.
  void append(const FeatureMatrix& features, const std::vector<uint32_t>& labels,
              const std::string& cloudName, const ClassRoles& roles);
};

/// Trains a C-SVC with libsvm; libsvm's console output goes to the progress sink; cancel is
/// honoured between solver iterations.
Result<Model> trainModel(const TrainingSet& set, const FeatureConfig& features,
                         const PreprocessConfig& preprocess, const TrainOptions& options,
                         Progress* progress = nullptr);

/// How fits that share one kernel matrix run: the threads they use and the most memory the
/// matrix may take (bytes; past it each fit computes its kernel itself, as trainModel does).
struct SharedKernelOptions {
  int threads = 1;
  std::size_t memory = 0;
};

/// The bytes a shared kernel matrix of `samples` points takes (libsvm's precomputed layout).
std::size_t kernelMatrixBytes(std::size_t samples);
/// How many rows of `set` a fit with `options` uses (the stratified sample's size).
std::size_t trainingSampleCount(const TrainingSet& set, const TrainOptions& options);

/// Fits of one training set that differ only in C and class weights (the same kernel, gamma,
/// degree, sample and scaling): the kernel matrix of the sample is computed once, with libsvm's
/// own arithmetic, and every fit's solver reads it (libsvm's precomputed kernel), so each model
/// is the one trainModel fits with that option: the same support vectors, coefficients and
/// offset, bit for bit. Options that differ in more than C, a single option, or a matrix larger
/// than `shared.memory` fit one by one with trainModel. `fitted(k, model)` receives the model of
/// options[k] as soon as it is fitted, on the thread that fitted it (fits run on
/// `shared.threads` threads); `progress` is only asked about cancel, between fits.
using FittedCallback = std::function<void(std::size_t index, Result<Model> model)>;
void trainModelsAlongC(const TrainingSet& set, const FeatureConfig& features,
                       const PreprocessConfig& preprocess, const std::vector<TrainOptions>& options,
                       const SharedKernelOptions& shared, const FittedCallback& fitted,
                       Progress* progress = nullptr);

}  // namespace peduncle::core
