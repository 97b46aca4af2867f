#include "peduncle/core/detector/Model.h"

#include <libsvm/svm.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <numeric>
#include <random>
#include <sstream>

#include "base/FileBytes.h"
#include "peduncle/core/base/AtomicFile.h"
#include "peduncle/core/cloud/LabelSchema.h"
#include "peduncle/core/eval/Evaluate.h"

namespace peduncle::core {

namespace {

constexpr const char* kMagic = "peduncle-model";

std::string hex64(uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

/// A temporary file removed at scope exit (libsvm reads and writes models by file name only).
class TempFile {
 public:
  TempFile() {
    std::string pattern =
        (std::filesystem::temp_directory_path() / "peduncle-libsvm-XXXXXX").string();
    std::vector<char> buf(pattern.begin(), pattern.end());
    buf.push_back('\0');
    const int fd = mkstemp(buf.data());
    if (fd >= 0) {
      ::close(fd);
      m_path = buf.data();
    }
  }
  ~TempFile() {
    if (!m_path.empty())
      std::remove(m_path.c_str());
  }
  const std::string& path() const { return m_path; }
  bool ok() const { return !m_path.empty(); }

 private:
  std::string m_path;
};

int libsvmKernel(Kernel k) {
  switch (k) {
    case Kernel::Linear:
      return LINEAR;
    case Kernel::Poly:
      return POLY;
    case Kernel::Rbf:
      return RBF;
    case Kernel::Sigmoid:
      return SIGMOID;
  }
  return RBF;
}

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

/// libsvm's svm_save_model and svm_load_model switch the process locale with setlocale(), which
/// is not thread-safe; parallel training (the tuning grid) must not call them concurrently.
std::mutex& libsvmFileMutex() {
  static std::mutex m;
  return m;
}

void installPrintHook() {
  static std::once_flag once;
  std::call_once(once, [] { svm_set_print_string_function(&libsvmPrint); });
}

nlohmann::ordered_json preprocessJson(const PreprocessConfig& p) {
  nlohmann::ordered_json j;
  j["sor"] = p.sorEnabled;
  j["sor_mean_k"] = p.sorMeanK;
  j["sor_stddev_mul"] = p.sorStddevMul;
  j["voxel_leaf"] = p.voxelLeaf;
  return j;
}

}  // namespace

const char* kernelName(Kernel kernel) {
  switch (kernel) {
    case Kernel::Linear:
      return "linear";
    case Kernel::Poly:
      return "poly";
    case Kernel::Rbf:
      return "rbf";
    case Kernel::Sigmoid:
      return "sigmoid";
  }
  return "rbf";
}

Result<Kernel> kernelFromName(const std::string& name) {
  for (Kernel k : {Kernel::Linear, Kernel::Poly, Kernel::Rbf, Kernel::Sigmoid})
    if (name == kernelName(k))
      return k;
  return Error{"", "unknown kernel '" + name + "' (known: linear, poly, rbf, sigmoid)"};
}

Model::Model() = default;
Model::~Model() {
  if (m_svm)
    svm_free_and_destroy_model(&m_svm);
}
Model::Model(Model&& o) noexcept
    : features(o.features),
      preprocess(o.preprocess),
      scaling(std::move(o.scaling)),
      params(o.params),
      training(std::move(o.training)),
      m_svm(o.m_svm),
      m_libsvmText(std::move(o.m_libsvmText)),
      m_orientation(o.m_orientation) {
  o.m_svm = nullptr;
}
Model& Model::operator=(Model&& o) noexcept {
  if (this != &o) {
    if (m_svm)
      svm_free_and_destroy_model(&m_svm);
    features = o.features;
    preprocess = o.preprocess;
    scaling = std::move(o.scaling);
    params = o.params;
    training = std::move(o.training);
    m_svm = o.m_svm;
    m_libsvmText = std::move(o.m_libsvmText);
    m_orientation = o.m_orientation;
    o.m_svm = nullptr;
  }
  return *this;
}

std::size_t Model::supportVectors() const {
  return m_svm ? static_cast<std::size_t>(m_svm->l) : 0;
}

Status Model::adopt(const std::string& text) {
  TempFile tmp;
  if (!tmp.ok())
    return Error{"", "cannot create a temporary file for libsvm"};
  {
    std::ofstream out(tmp.path(), std::ios::binary);
    out << text;
    if (!out)
      return Error{"", "cannot write a temporary file for libsvm"};
  }
  svm_model* model = nullptr;
  {
    std::lock_guard<std::mutex> lock(libsvmFileMutex());
    model = svm_load_model(tmp.path().c_str());
  }
  if (!model)
    return Error{"", "the libsvm model section is malformed"};
  auto reject = [&](const std::string& why) -> Status {
    svm_free_and_destroy_model(&model);
    return Error{"", why};
  };
  if (model->param.svm_type != C_SVC)
    return reject("the libsvm model is not a C-SVC");
  if (model->nr_class != 2 || !model->label)
    return reject("the libsvm model has " + std::to_string(model->nr_class) +
                  " classes; a detector has 2 (peduncle, other)");
  const int a = model->label[0], b = model->label[1];
  if (!((a == 1 && b == -1) || (a == -1 && b == 1)))
    return reject("the libsvm model's class labels are not +1/-1");
  if (model->param.kernel_type != libsvmKernel(params.kernel))
    return reject("the libsvm model's kernel does not match the header's '" +
                  std::string(kernelName(params.kernel)) + "'");
  if (model->l <= 0)
    return reject("the libsvm model has no support vectors");
  for (int i = 0; i < model->l; ++i)
    for (const svm_node* n = model->SV[i]; n->index != -1; ++n)
      if (n->index < 1 || n->index > dimension() || !std::isfinite(n->value))
        return reject("support vector " + std::to_string(i) + " has feature index " +
                      std::to_string(n->index) + " outside 1.." + std::to_string(dimension()));
  if (m_svm)
    svm_free_and_destroy_model(&m_svm);
  m_svm = model;
  m_libsvmText = text;
  m_orientation = a == 1 ? 1.0 : -1.0;
  return {};
}

double Model::decisionLibsvm(const float* row) const {
  const int d = dimension();
  std::vector<svm_node> nodes;
  nodes.reserve(static_cast<std::size_t>(d) + 1);
  for (int k = 0; k < d; ++k) {
    double v = row[k];
    if (scaling.enabled())
      v = (v - scaling.mean[k]) / scaling.scale[k];
    if (v != 0.0)
      nodes.push_back({k + 1, v});
  }
  nodes.push_back({-1, 0.0});
  double value = 0;
  svm_predict_values(m_svm, nodes.data(), &value);
  return m_orientation * value;
}

Result<Model> Model::fromLibsvmText(const std::string& text, const FeatureConfig& features,
                                    const SvmParams& params) {
  Model m;
  m.features = features;
  m.params = params;
  if (Status st = m.adopt(text); !st.ok())
    return st.error();
  return m;
}

Status Model::save(const std::string& path) const {
  if (!m_svm)
    return Error{path, "no model to save"};
  nlohmann::ordered_json h;
  h["format"] = kMagic;
  h["version"] = kFormatVersion;
  h["features"] = nlohmann::json::parse(features.toJson());
  h["preprocess"] = preprocessJson(preprocess);
  if (scaling.enabled())
    h["scaling"] = {{"mean", scaling.mean}, {"scale", scaling.scale}};
  else
    h["scaling"] = nullptr;
  h["svm"] = {{"type", "c_svc"},
              {"kernel", kernelName(params.kernel)},
              {"gamma", params.gamma},
              {"C", params.C},
              {"degree", params.degree},
              {"coef0", params.coef0},
              {"balance", params.balance},
              {"probability", params.probability},
              {"support_vectors", supportVectors()}};
  h["training"] = {{"clouds", training.clouds},
                   {"points", training.points},
                   {"positives", training.positives},
                   {"available", training.available},
                   {"max_samples", training.maxSamples},
                   {"seed", training.seed},
                   {"seconds", training.seconds},
                   {"train_auc_pr", training.trainAucPr},
                   {"train_average_precision", training.trainAveragePrecision}};
  h["labels"] = {{"positive", LabelSchema::instance().nameOf(kPeduncle)},
                 {"negative", {"pepper", "other"}}};
  h["libsvm_bytes"] = m_libsvmText.size();
  h["libsvm_fnv1a64"] = hex64(detail::fnv1a64(m_libsvmText));
  const std::string contents = std::string(kMagic) + " " + std::to_string(kFormatVersion) + "\n" +
                               h.dump() + "\n" + m_libsvmText;
  return writeFileAtomically(path, contents);
}

Result<Model> Model::load(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec))
    return Error{path, "no such file"};
  if (std::filesystem::is_directory(path, ec))
    return Error{path, "is a directory, not a model"};
  const std::string bytes = detail::readFileBytes(path);
  if (bytes.empty())
    return Error{path, "the model file is empty"};
  const auto firstEnd = bytes.find('\n');
  const std::string first = bytes.substr(0, std::min<std::size_t>(firstEnd, 64));
  const std::string prefix = std::string(kMagic) + " ";
  if (first.compare(0, prefix.size(), prefix) != 0)
    return Error{path,
                 "not a Peduncle Studio model (the first line is not 'peduncle-model "
                 "<version>')"};
  int version = 0;
  try {
    version = std::stoi(first.substr(prefix.size()));
  } catch (const std::exception&) {
    return Error{path, "model version '" + first.substr(prefix.size()) + "' is not a number"};
  }
  if (version != kFormatVersion)
    return Error{path, "model format version " + std::to_string(version) +
                           " is not supported (this build reads version " +
                           std::to_string(kFormatVersion) + ")"};
  if (firstEnd == std::string::npos)
    return Error{path, "model is truncated: no header"};
  const auto headerEnd = bytes.find('\n', firstEnd + 1);
  if (headerEnd == std::string::npos)
    return Error{path, "model is truncated inside its header"};
  nlohmann::json h;
  try {
    h = nlohmann::json::parse(bytes.substr(firstEnd + 1, headerEnd - firstEnd - 1));
  } catch (const std::exception& e) {
    return Error{path, std::string("the model header is not valid JSON (") + e.what() + ")"};
  }
  Model m;
  std::string field;
  try {
    field = "features";
    auto fc = FeatureConfig::fromJson(h.at("features").dump());
    if (!fc.ok())
      return Error{path, "model header: " + fc.error().reason};
    m.features = fc.value();
    field = "preprocess";
    const auto& p = h.at("preprocess");
    m.preprocess.sorEnabled = p.at("sor").get<bool>();
    m.preprocess.sorMeanK = p.at("sor_mean_k").get<int>();
    m.preprocess.sorStddevMul = p.at("sor_stddev_mul").get<double>();
    m.preprocess.voxelLeaf = p.at("voxel_leaf").get<double>();
    field = "svm";
    const auto& s = h.at("svm");
    auto kernel = kernelFromName(s.at("kernel").get<std::string>());
    if (!kernel.ok())
      return Error{path, "model header: " + kernel.error().reason};
    m.params.kernel = kernel.value();
    m.params.gamma = s.at("gamma").get<double>();
    m.params.C = s.at("C").get<double>();
    m.params.degree = s.at("degree").get<int>();
    m.params.coef0 = s.at("coef0").get<double>();
    m.params.balance = s.at("balance").get<bool>();
    m.params.probability = s.at("probability").get<bool>();
    field = "scaling";
    if (!h.at("scaling").is_null()) {
      m.scaling.mean = h["scaling"].at("mean").get<std::vector<float>>();
      m.scaling.scale = h["scaling"].at("scale").get<std::vector<float>>();
      const auto d = static_cast<std::size_t>(m.features.dimension());
      if (m.scaling.mean.size() != d || m.scaling.scale.size() != d)
        return Error{path, "model header: scaling has " + std::to_string(m.scaling.mean.size()) +
                               " entries for " + std::to_string(d) + " features"};
      for (float v : m.scaling.scale)
        if (!(v > 0) || !std::isfinite(v))
          return Error{path, "model header: a scale is not positive"};
    }
    field = "training";
    const auto& t = h.at("training");
    m.training.clouds = t.at("clouds").get<std::vector<std::string>>();
    m.training.points = t.at("points").get<std::size_t>();
    m.training.positives = t.at("positives").get<std::size_t>();
    m.training.available = t.value("available", m.training.points);
    m.training.maxSamples = t.at("max_samples").get<std::size_t>();
    m.training.seed = t.at("seed").get<uint32_t>();
    m.training.seconds = t.at("seconds").get<double>();
    m.training.trainAucPr = t.value("train_auc_pr", -1.0);
    m.training.trainAveragePrecision = t.value("train_average_precision", -1.0);
    field = "libsvm_bytes";
    const auto expected = h.at("libsvm_bytes").get<std::size_t>();
    field = "libsvm_fnv1a64";
    const auto checksum = h.at("libsvm_fnv1a64").get<std::string>();
    const std::string body = bytes.substr(headerEnd + 1);
    if (body.size() < expected)
      return Error{path, "model is truncated: the header announces " + std::to_string(expected) +
                             " bytes of libsvm model but the file holds " +
                             std::to_string(body.size())};
    if (body.size() > expected)
      return Error{path, "model has " + std::to_string(body.size() - expected) +
                             " unexpected bytes after its libsvm model"};
    if (hex64(detail::fnv1a64(body)) != checksum)
      return Error{path, "model checksum mismatch: the libsvm section was modified or damaged"};
    if (Status st = m.adopt(body); !st.ok())
      return Error{path, st.error().reason};
    field = "svm.support_vectors";
    if (s.contains("support_vectors") &&
        s["support_vectors"].get<std::size_t>() != m.supportVectors())
      return Error{path, "model header announces " + s["support_vectors"].dump() +
                             " support vectors, the libsvm model has " +
                             std::to_string(m.supportVectors())};
  } catch (const std::exception& e) {
    return Error{path, "model header: missing or bad field '" + field + "' (" + e.what() + ")"};
  }
  return m;
}

void TrainingSet::append(const FeatureMatrix& features, const std::vector<uint32_t>& labels,
                         const std::string& cloudName) {
  if (dimension == 0)
    dimension = static_cast<int>(features.cols());
  if (!cloudName.empty())
    clouds.push_back(cloudName);
  for (Eigen::Index i = 0; i < features.rows(); ++i) {
    const uint32_t l = labels[static_cast<std::size_t>(i)];
    if (l != kPeduncle && l != kPepper && l != kOtherPlant)
      continue;
    y.push_back(l == kPeduncle ? 1 : -1);
    values.insert(values.end(), features.values.row(i).data(),
                  features.values.row(i).data() + features.cols());
  }
}

std::vector<std::size_t> stratifiedSample(const std::vector<int8_t>& y, std::size_t maxSamples,
                                          uint32_t seed) {
  std::vector<std::size_t> pos, neg;
  for (std::size_t i = 0; i < y.size(); ++i)
    (y[i] > 0 ? pos : neg).push_back(i);
  std::vector<std::size_t> out;
  if (maxSamples == 0 || maxSamples >= y.size()) {
    out.resize(y.size());
    std::iota(out.begin(), out.end(), 0);
    return out;
  }
  std::mt19937 rng(seed);
  const double f = double(maxSamples) / double(y.size());
  auto take = [&](std::vector<std::size_t>& v) {
    std::size_t k = static_cast<std::size_t>(std::llround(f * double(v.size())));
    k = std::max<std::size_t>(std::min<std::size_t>(1, v.size()), std::min(k, v.size()));
    // Partial Fisher-Yates with our own index draw: the same sample on every platform.
    for (std::size_t i = 0; i < k; ++i) {
      const std::size_t j = i + static_cast<std::size_t>(rng() % (v.size() - i));
      std::swap(v[i], v[j]);
    }
    out.insert(out.end(), v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k));
  };
  take(pos);
  take(neg);
  std::sort(out.begin(), out.end());
  return out;
}

Result<Model> trainModel(const TrainingSet& set, const FeatureConfig& features,
                         const PreprocessConfig& preprocess, const TrainOptions& options,
                         Progress* progress) {
  const auto start = std::chrono::steady_clock::now();
  const int d = set.dimension;
  if (d != features.dimension())
    return Error{"", "training features have " + std::to_string(d) +
                         " columns, the feature "
                         "configuration " +
                         std::to_string(features.dimension())};
  const std::size_t nPos = static_cast<std::size_t>(std::count(set.y.begin(), set.y.end(), 1));
  const std::size_t nNeg = set.rows() - nPos;
  if (nPos == 0 || nNeg == 0)
    return Error{"", "training needs both peduncle and non-peduncle labelled points (got " +
                         std::to_string(nPos) + " peduncle and " + std::to_string(nNeg) +
                         " pepper/other)"};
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
    return Error{"", std::string("libsvm rejects the parameters: ") + why};

  installPrintHook();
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
    return Error{"", "cancelled"};
  }
  t_progress = nullptr;
  if (isCancelled(progress)) {
    svm_free_and_destroy_model(&trained);
    return Error{"", "cancelled"};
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
    return Error{"", "cannot write libsvm's model to a temporary file"};
  }
  svm_free_and_destroy_model(&trained);
  auto adopted = Model::fromLibsvmText(detail::readFileBytes(tmp.path()), features, options.svm);
  if (!adopted.ok())
    return adopted.error();
  Scaling scaling = std::move(model.scaling);
  model = std::move(adopted).value();
  model.preprocess = preprocess;
  model.scaling = std::move(scaling);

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
