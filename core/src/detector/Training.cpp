#include "peduncle/core/detector/Training.h"

#include <libsvm/svm.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <mutex>

#include "base/FileBytes.h"
#include "detector/LibsvmSupport.h"
#include "peduncle/core/cloud/LabelSchema.h"
#include "peduncle/core/detector/Sampling.h"

namespace peduncle::core {

using detail::libsvmFileMutex;
using detail::libsvmKernel;
using detail::TempFile;

namespace {

// libsvm talks through one global print function; route it to the Progress of the training
// running on this thread, and use it to honour cancel (libsvm prints '.' every 1000 solver
// iterations, so cancel lands within 1000 iterations).
struct TrainingCancelled {};
thread_local Progress* t_progress = nullptr;
thread_local std::size_t t_dots = 0;

void libsvmPrint(const char* text) {
  if (!t_progress)
    return;
  for (const char* p = text; *p; ++p)
    if (*p == '.')
      ++t_dots;
  if (t_progress->cancelled())
    throw TrainingCancelled{};
  const double fraction = 0.1 + 0.8 * (1.0 - 1.0 / (1.0 + double(t_dots) / 50.0));
  t_progress->report(fraction, "libsvm: " + std::to_string(t_dots * 1000) + " iterations");
}

}  // namespace

void detail::installLibsvmPrintHook() {
  static std::once_flag once;
  std::call_once(once, [] { svm_set_print_string_function(&libsvmPrint); });
}

void TrainingSet::append(const FeatureMatrix& features, const std::vector<uint32_t>& labels,
                         const std::string& cloudName, uint32_t positive) {
  append(features, labels, cloudName, ClassRoles::paper(positive));
}

void TrainingSet::append(const FeatureMatrix& features, const std::vector<uint32_t>& labels,
                         const std::string& cloudName, const ClassRoles& roles) {
  if (dimension == 0)
    dimension = static_cast<int>(features.cols());
  if (!cloudName.empty())
    clouds.push_back(cloudName);
  for (Eigen::Index i = 0; i < features.rows(); ++i) {
    const int role = roles.roleOf(labels[static_cast<std::size_t>(i)]);
    if (role == 0)
      continue;
    y.push_back(static_cast<int8_t>(role));
    values.insert(values.end(), features.values.row(i).data(),
                  features.values.row(i).data() + features.cols());
  }
}

Result<Model> trainModel(const TrainingSet& set, const FeatureConfig& features,
                         const PreprocessConfig& preprocess, const TrainOptions& options,
                         Progress* progress) {
  const auto start = std::chrono::steady_clock::now();
  const int d = set.dimension;
  if (d != features.dimension())
    return Error{"",
                 "training features have " + std::to_string(d) +
                     " columns, the feature "
                     "configuration " +
                     std::to_string(features.dimension()),
                 ErrorKind::Invalid};
  const std::size_t nPos = static_cast<std::size_t>(std::count(set.y.begin(), set.y.end(), 1));
  const std::size_t nNeg = set.rows() - nPos;
  if (nPos == 0 || nNeg == 0) {
    const auto named = options.labelNames.find(options.positiveLabel);
    const std::string name = named != options.labelNames.end()
                                 ? named->second
                                 : LabelSchema::instance().nameOf(options.positiveLabel);
    return Error{"",
                 "training needs both " + name + " and non-" + name + " labelled points (got " +
                     std::to_string(nPos) + " " + name + " and " + std::to_string(nNeg) +
                     " of the other classes)",
                 ErrorKind::Invalid};
  }
  const auto chosen = stratifiedSample(set.y, options.maxSamples, options.seed);
  const std::size_t n = chosen.size();

  Model model;
  model.features = features;
  model.preprocess = preprocess;
  model.params = options.svm;
  if (options.standardise) {
    model.scaling.mean.assign(static_cast<std::size_t>(d), 0.0f);
    model.scaling.scale.assign(static_cast<std::size_t>(d), 1.0f);
    for (int k = 0; k < d; ++k) {
      double sum = 0, sq = 0;
      for (std::size_t i : chosen) {
        const double v = set.values[i * static_cast<std::size_t>(d) + static_cast<std::size_t>(k)];
        sum += v;
        sq += v * v;
      }
      const double mean = sum / double(n);
      const double var = std::max(0.0, sq / double(n) - mean * mean);
      model.scaling.mean[static_cast<std::size_t>(k)] = static_cast<float>(mean);
      model.scaling.scale[static_cast<std::size_t>(k)] =
          var > 1e-12 ? static_cast<float>(std::sqrt(var)) : 1.0f;
    }
  }

  // libsvm problem: sparse rows (zeros omitted), +1 peduncle / -1 other.
  std::vector<svm_node> nodes;
  std::vector<std::size_t> rowStart(n);
  std::vector<double> y(n);
  nodes.reserve(n * (static_cast<std::size_t>(d) + 1));
  for (std::size_t r = 0; r < n; ++r) {
    const std::size_t i = chosen[r];
    rowStart[r] = nodes.size();
    for (int k = 0; k < d; ++k) {
      double v = set.values[i * static_cast<std::size_t>(d) + static_cast<std::size_t>(k)];
      if (model.scaling.enabled())
        v = (v - model.scaling.mean[k]) / model.scaling.scale[k];
      if (v != 0.0)
        nodes.push_back({k + 1, v});
    }
    nodes.push_back({-1, 0.0});
    y[r] = set.y[i];
  }
  std::vector<svm_node*> x(n);
  for (std::size_t r = 0; r < n; ++r)
    x[r] = nodes.data() + rowStart[r];
  svm_problem problem{};
  problem.l = static_cast<int>(n);
  problem.y = y.data();
  problem.x = x.data();

  svm_parameter param{};
  param.svm_type = C_SVC;
  param.kernel_type = libsvmKernel(options.svm.kernel);
  param.degree = options.svm.degree;
  param.gamma = options.svm.gamma;
  param.coef0 = options.svm.coef0;
  param.cache_size = options.svm.cacheMb;
  param.eps = options.svm.eps;
  param.C = options.svm.C;
  param.shrinking = 1;
  param.probability = options.svm.probability ? 1 : 0;
  int weightLabels[2] = {1, -1};
  double weights[2] = {1.0, 1.0};
  if (options.svm.balance) {
    std::size_t p = 0;
    for (double v : y)
      p += v > 0;
    weights[0] = double(n) / (2.0 * double(p));
    weights[1] = double(n) / (2.0 * double(n - p));
    param.nr_weight = 2;
    param.weight_label = weightLabels;
    param.weight = weights;
  }
  if (const char* why = svm_check_parameter(&problem, &param))
    return Error{"", std::string("libsvm rejects the parameters: ") + why, ErrorKind::Invalid};

  detail::installLibsvmPrintHook();
  reportProgress(progress, 0.05,
                 "Training " + std::string(kernelName(options.svm.kernel)) + " SVM on " +
                     std::to_string(n) + " points");
  t_progress = progress;
  t_dots = 0;
  svm_model* trained = nullptr;
  try {
    trained = svm_train(&problem, &param);
  } catch (const TrainingCancelled&) {
    t_progress = nullptr;
    return Error::cancelled();
  }
  t_progress = nullptr;
  if (isCancelled(progress)) {
    svm_free_and_destroy_model(&trained);
    return Error::cancelled();
  }
  // Round-trip through libsvm's text format: the model becomes self-contained (it no longer
  // points into `nodes`) and is exactly what a saved file will hold.
  TempFile tmp;
  int saved = -1;
  if (tmp.ok()) {
    std::lock_guard<std::mutex> lock(libsvmFileMutex());
    saved = svm_save_model(tmp.path().c_str(), trained);
  }
  if (saved != 0) {
    svm_free_and_destroy_model(&trained);
    return Error{"", "cannot write libsvm's model to a temporary file", ErrorKind::Io};
  }
  svm_free_and_destroy_model(&trained);
  auto adopted = Model::fromLibsvmText(detail::readFileBytes(tmp.path()), features, options.svm);
  if (!adopted.ok())
    return adopted.error();
  Scaling scaling = std::move(model.scaling);
  model = std::move(adopted).value();
  model.preprocess = preprocess;
  model.scaling = std::move(scaling);
  model.positiveLabel = options.positiveLabel;
  const ClassRoles roles = options.roles();
  model.negativeLabels = roles.negatives;
  model.ignoredLabels = roles.ignored;
  model.labelNames = options.labelNames;

  model.training.clouds = set.clouds;
  model.training.points = n;
  model.training.positives = static_cast<std::size_t>(
      std::count_if(chosen.begin(), chosen.end(), [&](std::size_t i) { return set.y[i] > 0; }));
  model.training.available = set.rows();
  model.training.maxSamples = options.maxSamples;
  model.training.seed = options.seed;
  model.training.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  reportProgress(progress, 1.0,
                 "Trained: " + std::to_string(model.supportVectors()) + " support vectors");
  return model;
}

}  // namespace peduncle::core
