#include "peduncle/core/detector/Training.h"

#include <libsvm/svm.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <thread>

#include "base/FileBytes.h"
#include "detector/LibsvmSupport.h"
#include "peduncle/core/cloud/LabelSchema.h"
#include "peduncle/core/detector/Sampling.h"

namespace peduncle::core {

using detail::libsvmFileMutex;
using detail::libsvmKernel;
using detail::TempFile;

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

namespace {

/// What every fit of one training set and one sample shares: the chosen rows, the scaling and
/// libsvm's sparse rows (zeros omitted), +1 positive / -1 other.
struct LibsvmProblem {
  std::vector<std::size_t> chosen;
  Scaling scaling;
  detail::SparseRows rows;
  const svm_problem& problem() const { return rows.problem(); }
};

Result<LibsvmProblem> buildProblem(const TrainingSet& set, const FeatureConfig& features,
                                   const TrainOptions& options) {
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
  LibsvmProblem p;
  p.chosen = stratifiedSample(set.y, options.maxSamples, options.seed);
  const std::size_t n = p.chosen.size();
  if (options.standardise) {
    p.scaling.mean.assign(static_cast<std::size_t>(d), 0.0f);
    p.scaling.scale.assign(static_cast<std::size_t>(d), 1.0f);
    for (int k = 0; k < d; ++k) {
      double sum = 0, sq = 0;
      for (std::size_t i : p.chosen) {
        const double v = set.values[i * static_cast<std::size_t>(d) + static_cast<std::size_t>(k)];
        sum += v;
        sq += v * v;
      }
      const double mean = sum / double(n);
      const double var = std::max(0.0, sq / double(n) - mean * mean);
      p.scaling.mean[static_cast<std::size_t>(k)] = static_cast<float>(mean);
      p.scaling.scale[static_cast<std::size_t>(k)] =
          var > 1e-12 ? static_cast<float>(std::sqrt(var)) : 1.0f;
    }
  }
  p.rows.reserve(n, static_cast<std::size_t>(d));
  for (std::size_t i : p.chosen) {
    const float* row = &set.values[i * static_cast<std::size_t>(d)];
    p.rows.add(
        d,
        [&](int k) {
          double v = row[k];
          if (p.scaling.enabled())
            v = (v - p.scaling.mean[k]) / p.scaling.scale[k];
          return v;
        },
        set.y[i]);
  }
  p.rows.finish();
  return p;
}

/// "rbf SVM on N points" for the progress.
std::string svmDescription(const SvmParams& svm, std::size_t n) {
  return std::string(kernelName(svm.kernel)) + " SVM on " + std::to_string(n) + " points";
}

/// libsvm's parameters for `svm` (class weights, when asked, point into `weights`).
svm_parameter libsvmParameter(const SvmParams& svm, const std::vector<double>& y,
                              std::array<int, 2>& weightLabels, std::array<double, 2>& weights) {
  svm_parameter param{};
  param.svm_type = C_SVC;
  param.kernel_type = libsvmKernel(svm.kernel);
  param.degree = svm.degree;
  param.gamma = svm.gamma;
  param.coef0 = svm.coef0;
  param.cache_size = svm.cacheMb;
  param.eps = svm.eps;
  param.C = svm.C;
  param.shrinking = 1;
  param.probability = svm.probability ? 1 : 0;
  weightLabels = {1, -1};
  weights = {1.0, 1.0};
  if (svm.balance) {
    const std::size_t n = y.size();
    std::size_t p = 0;
    for (double v : y)
      p += v > 0;
    weights[0] = double(n) / (2.0 * double(p));
    weights[1] = double(n) / (2.0 * double(n - p));
    param.nr_weight = 2;
    param.weight_label = weightLabels.data();
    param.weight = weights.data();
  }
  return param;
}

/// The trained libsvm model as a Model: round-trips through libsvm's text format so that the
/// model becomes self-contained (it no longer points into the problem's rows) and is exactly
/// what a saved file will hold. Frees `trained`.
Result<Model> adoptTrained(svm_model* trained, const LibsvmProblem& p, const TrainingSet& set,
                           const FeatureConfig& features, const PreprocessConfig& preprocess,
                           const TrainOptions& options,
                           std::chrono::steady_clock::time_point start) {
  TempFile tmp;
  int saved = -1;
  if (tmp.ok()) {
    std::lock_guard<std::mutex> lock(libsvmFileMutex());
    saved = svm_save_model(tmp.path().c_str(), trained);
  }
  svm_free_and_destroy_model(&trained);
  if (saved != 0)
    return Error{"", "cannot write libsvm's model to a temporary file", ErrorKind::Io};
  auto adopted = Model::fromLibsvmText(detail::readFileBytes(tmp.path()), features, options.svm);
  if (!adopted.ok())
    return adopted.error();
  Model model = std::move(adopted).value();
  model.preprocess = preprocess;
  model.scaling = p.scaling;
  model.positiveLabel = options.positiveLabel;
  const ClassRoles roles = options.roles();
  model.negativeLabels = roles.negatives;
  model.ignoredLabels = roles.ignored;
  model.labelNames = options.labelNames;

  model.training.clouds = set.clouds;
  model.training.points = p.chosen.size();
  model.training.positives = static_cast<std::size_t>(
      std::count_if(p.chosen.begin(), p.chosen.end(), [&](std::size_t i) { return set.y[i] > 0; }));
  model.training.available = set.rows();
  model.training.maxSamples = options.maxSamples;
  model.training.seed = options.seed;
  model.training.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return model;
}

}  // namespace

Result<Model> trainModel(const TrainingSet& set, const FeatureConfig& features,
                         const PreprocessConfig& preprocess, const TrainOptions& options,
                         Progress* progress) {
  const auto start = std::chrono::steady_clock::now();
  auto built = buildProblem(set, features, options);
  if (!built.ok())
    return built.error();
  const LibsvmProblem& p = built.value();
  std::array<int, 2> weightLabels{};
  std::array<double, 2> weights{};
  const svm_parameter param = libsvmParameter(options.svm, p.rows.y(), weightLabels, weights);
  auto trained = detail::runSvmTrain(p.problem(), param,
                                     svmDescription(options.svm, p.chosen.size()), progress);
  if (!trained.ok())
    return trained.error();
  auto model = adoptTrained(trained.value(), p, set, features, preprocess, options, start);
  if (model.ok())
    reportProgress(
        progress, 1.0,
        "Trained: " + std::to_string(model.value().supportVectors()) + " support vectors");
  return model;
}

namespace {

/// body(0..count-1) on `threads` threads, each index once.
template <typename Body>
void inParallel(int threads, std::size_t count, const Body& body) {
  std::atomic<std::size_t> next{0};
  auto work = [&] {
    for (std::size_t k = next++; k < count; k = next++)
      body(k);
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads && std::size_t(t) < count; ++t)
    pool.emplace_back(work);
  work();
  for (auto& t : pool)
    t.join();
}

/// libsvm's powi: square and multiply from the lowest bit, in that order.
double libsvmPowi(double base, int times) {
  double square = base, result = 1.0;
  for (int t = times; t > 0; t /= 2) {
    if (t % 2 == 1)
      result *= square;
    square = square * square;
  }
  return result;
}

/// The kernel matrix of a problem in libsvm's precomputed layout (row r: {0, r + 1}, then
/// {c + 1, K(r, c)} for every column c, then {-1}), each value computed exactly as libsvm's own
/// kernel functions compute it (a dot product summed in index order, the same expression
/// around it), so that the solver sees the very numbers it would have computed itself.
struct KernelMatrix {
  std::vector<svm_node> nodes;
  std::vector<svm_node*> x;
};

void buildKernelMatrix(const LibsvmProblem& p, int d, const SvmParams& svm, int threads,
                       KernelMatrix& out) {
  const std::size_t n = p.rows.rows();
  const std::size_t dim = static_cast<std::size_t>(d);
  const std::size_t stride = n + 2;
  // Dense rows and their transpose (zeros where libsvm's sparse rows omit a value: adding a
  // zero product does not change a sum in index order).
  std::vector<double> dense(n * dim, 0.0), columns(dim * n, 0.0);
  for (std::size_t r = 0; r < n; ++r)
    for (const svm_node* e = p.rows.x()[r]; e->index != -1; ++e) {
      const std::size_t k = static_cast<std::size_t>(e->index - 1);
      dense[r * dim + k] = e->value;
      columns[k * n + r] = e->value;
    }
  std::vector<double> square(n, 0.0);
  for (std::size_t r = 0; r < n; ++r) {
    double sum = 0;
    for (std::size_t k = 0; k < dim; ++k)
      sum += dense[r * dim + k] * dense[r * dim + k];
    square[r] = sum;
  }
  out.nodes.resize(n * stride);
  out.x.resize(n);
  for (std::size_t r = 0; r < n; ++r) {
    svm_node* row = out.nodes.data() + r * stride;
    out.x[r] = row;
    row[0] = {0, double(r + 1)};
    row[n + 1] = {-1, 0.0};
  }
  const Kernel kernel = svm.kernel;
  const double gamma = svm.gamma, coef0 = svm.coef0;
  const int degree = svm.degree;
  constexpr std::size_t kTile = 64;
  const std::size_t tiles = (n + kTile - 1) / kTile;
  // Tiles of 64 x 64 at and above the diagonal, each written to both of its places.
  inParallel(threads, tiles, [&](std::size_t bi) {
    std::array<double, kTile> acc;
    {
      const std::size_t i0 = bi * kTile, i1 = std::min(n, i0 + kTile);
      for (std::size_t bj = bi; bj < tiles; ++bj) {
        const std::size_t j0 = bj * kTile, j1 = std::min(n, j0 + kTile), w = j1 - j0;
        for (std::size_t i = i0; i < i1; ++i) {
          std::fill(acc.begin(), acc.begin() + static_cast<std::ptrdiff_t>(w), 0.0);
          for (std::size_t k = 0; k < dim; ++k) {
            const double a = dense[i * dim + k];
            const double* b = columns.data() + k * n + j0;
            for (std::size_t j = 0; j < w; ++j)
              acc[j] += a * b[j];
          }
          for (std::size_t j = 0; j < w; ++j) {
            const double dot = acc[j];
            double value = dot;
            switch (kernel) {
              case Kernel::Rbf:
                value = std::exp(-gamma * (square[i] + square[j0 + j] - 2 * dot));
                break;
              case Kernel::Poly:
                value = libsvmPowi(gamma * dot + coef0, degree);
                break;
              case Kernel::Sigmoid:
                value = std::tanh(gamma * dot + coef0);
                break;
              case Kernel::Linear:
                break;
            }
            out.nodes[i * stride + j0 + j + 1].index = static_cast<int>(j0 + j + 1);
            out.nodes[i * stride + j0 + j + 1].value = value;
            out.nodes[(j0 + j) * stride + i + 1].index = static_cast<int>(i + 1);
            out.nodes[(j0 + j) * stride + i + 1].value = value;
          }
        }
      }
    }
  });
}

bool sameFitButC(const TrainOptions& a, const TrainOptions& b) {
  return a.svm.kernel == b.svm.kernel && a.svm.gamma == b.svm.gamma &&
         a.svm.degree == b.svm.degree && a.svm.coef0 == b.svm.coef0 && a.svm.eps == b.svm.eps &&
         !a.svm.probability && !b.svm.probability && a.standardise == b.standardise &&
         a.maxSamples == b.maxSamples && a.seed == b.seed;
}

}  // namespace

std::size_t kernelMatrixBytes(std::size_t samples) {
  return samples * (samples + 2) * sizeof(svm_node) + samples * 64 * sizeof(double);
}

std::size_t trainingSampleCount(const TrainingSet& set, const TrainOptions& options) {
  return options.maxSamples == 0 ? set.rows() : std::min(set.rows(), options.maxSamples);
}

void trainModelsAlongC(const TrainingSet& set, const FeatureConfig& features,
                       const PreprocessConfig& preprocess, const std::vector<TrainOptions>& options,
                       const SharedKernelOptions& shared, const FittedCallback& fitted,
                       Progress* progress) {
  if (options.empty())
    return;
  const int threads = std::max(1, shared.threads);
  bool sharable = options.size() > 1;
  for (const auto& o : options)
    sharable = sharable && sameFitButC(options.front(), o);
  if (sharable && kernelMatrixBytes(trainingSampleCount(set, options.front())) > shared.memory)
    sharable = false;
  if (!sharable) {  // each on its own, as trainModel fits it
    inParallel(threads, options.size(), [&](std::size_t k) {
      fitted(k, isCancelled(progress) ? Result<Model>(Error::cancelled())
                                      : trainModel(set, features, preprocess, options[k]));
    });
    return;
  }

  const auto start = std::chrono::steady_clock::now();
  auto built = buildProblem(set, features, options.front());
  if (!built.ok()) {
    for (std::size_t k = 0; k < options.size(); ++k)
      fitted(k, built.error());
    return;
  }
  const LibsvmProblem& p = built.value();
  const std::size_t n = p.chosen.size();
  KernelMatrix matrix;
  buildKernelMatrix(p, set.dimension, options.front().svm, threads, matrix);
  const double matrixSeconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  svm_problem precomputed = p.problem();
  precomputed.x = matrix.x.data();

  inParallel(threads, options.size(), [&](std::size_t k) {
    if (isCancelled(progress))
      return fitted(k, Error::cancelled());
    const auto fitStart = std::chrono::steady_clock::now();
    std::array<int, 2> weightLabels{};
    std::array<double, 2> weights{};
    const svm_parameter param = libsvmParameter(options[k].svm, p.rows.y(), weightLabels, weights);
    svm_parameter lookup = param;
    lookup.kernel_type = PRECOMPUTED;
    auto trained =
        detail::runSvmTrain(precomputed, lookup, svmDescription(options[k].svm, n), nullptr);
    if (!trained.ok())
      return fitted(k, trained.error());
    // The same model as a fit on the features: the support vectors are the problem's own
    // rows (libsvm records which), the parameters the kernel's.
    svm_model* m = trained.value();
    for (int s = 0; s < m->l; ++s)
      m->SV[s] = p.rows.x()[static_cast<std::size_t>(m->sv_indices[s] - 1)];
    m->param = param;
    auto model = adoptTrained(m, p, set, features, preprocess, options[k], fitStart);
    if (model.ok())
      model.value().training.seconds += matrixSeconds / double(options.size());
    fitted(k, std::move(model));
  });
}

}  // namespace peduncle::core
