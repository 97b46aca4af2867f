#include "peduncle/core/detector/Model.h"

#include <libsvm/svm.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>

#include "base/FileBytes.h"
#include "base/JsonLimits.h"
#include "detector/LibsvmSupport.h"
#include "detector/LibsvmText.h"
#include "peduncle/core/base/AtomicFile.h"
#include "peduncle/core/cloud/LabelSchema.h"

namespace peduncle::core {

using detail::libsvmKernel;

namespace {

constexpr const char* kMagic = "peduncle-model";

std::string hex64(uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(v));
  return buf;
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
  return Error{"", "unknown kernel '" + name + "' (known: linear, poly, rbf, sigmoid)",
               ErrorKind::Invalid};
}

Model::Model() = default;

std::string Model::className(uint32_t id) const {
  const auto it = labelNames.find(id);
  return it != labelNames.end() ? it->second : LabelSchema::instance().nameOf(id);
}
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
      positiveLabel(o.positiveLabel),
      negativeLabels(std::move(o.negativeLabels)),
      ignoredLabels(std::move(o.ignoredLabels)),
      labelNames(std::move(o.labelNames)),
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
    positiveLabel = o.positiveLabel;
    negativeLabels = std::move(o.negativeLabels);
    ignoredLabels = std::move(o.ignoredLabels);
    labelNames = std::move(o.labelNames);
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

Status Model::adopt(std::string text) {
  detail::LibsvmExpectation expect;
  expect.kernelType = libsvmKernel(params.kernel);
  expect.kernelName = kernelName(params.kernel);
  expect.dimension = dimension();
  detail::SvmModelPtr model;
  if (std::string why = detail::parseLibsvmModel(text, expect, model); !why.empty())
    return Error{"", why, ErrorKind::Format};
  if (m_svm)
    svm_free_and_destroy_model(&m_svm);
  m_orientation = model->label[0] == 1 ? 1.0 : -1.0;
  m_svm = model.release();
  m_libsvmText = std::move(text);
  return {};
}

namespace {

/// One row as libsvm's sparse nodes, standardised when the model is.
std::vector<svm_node> libsvmNodes(const float* row, int d, const Scaling& scaling) {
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
  return nodes;
}

}  // namespace

double Model::decisionLibsvm(const float* row) const {
  const auto nodes = libsvmNodes(row, dimension(), scaling);
  double value = 0;
  svm_predict_values(m_svm, nodes.data(), &value);
  return m_orientation * value;
}

bool Model::hasProbabilities() const {
  return m_svm && svm_check_probability_model(m_svm) == 1;
}

double Model::peduncleProbability(const float* row) const {
  if (!hasProbabilities())
    return std::numeric_limits<double>::quiet_NaN();
  const auto nodes = libsvmNodes(row, dimension(), scaling);
  double p[2] = {0, 0};
  svm_predict_probability(m_svm, nodes.data(), p);
  return p[m_orientation > 0 ? 0 : 1];  // libsvm orders them as model->label; +1 is peduncle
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
    return Error{path, "no model to save", ErrorKind::Invalid};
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
  {
    const ClassRoles r = roles();
    auto names = [&](const std::vector<uint32_t>& ids) {
      std::vector<std::string> out;
      for (uint32_t id : ids)
        out.push_back(className(id));
      return out;
    };
    h["labels"] = {{"positive", className(positiveLabel)}, {"negative", names(r.negatives)}};
    // A dataset's own schema or --ignore: the ids too, so evaluate scores exactly these classes.
    if (!labelNames.empty() || !r.ignored.empty()) {
      h["labels"]["ignore"] = names(r.ignored);
      h["labels"]["positive_id"] = positiveLabel;
      h["labels"]["negative_ids"] = r.negatives;
      h["labels"]["ignore_ids"] = r.ignored;
    }
  }
  h["libsvm_bytes"] = m_libsvmText.size();
  h["libsvm_fnv1a64"] = hex64(detail::fnv1a64(m_libsvmText));
  const std::string contents = std::string(kMagic) + " " + std::to_string(kFormatVersion) + "\n" +
                               h.dump() + "\n" + m_libsvmText;
  return writeFileAtomically(path, contents);
}

Result<Model> Model::load(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec))
    return Error{path, "no such file", ErrorKind::Io};
  if (std::filesystem::is_directory(path, ec))
    return Error{path, "is a directory, not a model", ErrorKind::Io};
  if (!std::filesystem::is_regular_file(path, ec))  // a FIFO or a device would block the read
    return Error{path, "is not a regular file, not a model", ErrorKind::Io};
  std::string bytes = detail::readFileBytes(path);
  if (bytes.empty())
    return Error{path, "the model file is empty", ErrorKind::Format};
  const auto firstEnd = bytes.find('\n');
  const std::string first = bytes.substr(0, std::min<std::size_t>(firstEnd, 64));
  const std::string prefix = std::string(kMagic) + " ";
  if (first.compare(0, prefix.size(), prefix) != 0)
    return Error{path,
                 "not a Peduncle Studio model (the first line is not 'peduncle-model "
                 "<version>')",
                 ErrorKind::Format};
  int version = 0;
  try {
    version = std::stoi(first.substr(prefix.size()));
  } catch (const std::exception&) {
    return Error{path, "model version '" + first.substr(prefix.size()) + "' is not a number",
                 ErrorKind::Format};
  }
  if (version != kFormatVersion)
    return Error{path,
                 "model format version " + std::to_string(version) +
                     " is not supported (this build reads version " +
                     std::to_string(kFormatVersion) + ")",
                 ErrorKind::Unsupported};
  if (firstEnd == std::string::npos)
    return Error{path, "model is truncated: no header", ErrorKind::Format};
  const auto headerEnd = bytes.find('\n', firstEnd + 1);
  if (headerEnd == std::string::npos)
    return Error{path, "model is truncated inside its header", ErrorKind::Format};
  const std::string_view headerText =
      std::string_view(bytes).substr(firstEnd + 1, headerEnd - firstEnd - 1);
  if (detail::jsonNestingDepth(headerText) > detail::kMaxJsonDepth)
    return Error{
        path,
        "the model header nests deeper than " + std::to_string(detail::kMaxJsonDepth) + " levels",
        ErrorKind::Format};
  nlohmann::json h;
  try {
    h = nlohmann::json::parse(headerText);
  } catch (const std::exception& e) {
    return Error{path, std::string("the model header is not valid JSON (") + e.what() + ")",
                 ErrorKind::Format};
  }
  Model m;
  std::string field;
  try {
    field = "features";
    auto fc = FeatureConfig::fromJson(h.at("features").dump());
    if (!fc.ok())
      return Error{path, "model header: " + fc.error().reason, ErrorKind::Format};
    m.features = fc.value();
    field = "preprocess";
    const auto& p = h.at("preprocess");
    m.preprocess.sorEnabled = p.at("sor").get<bool>();
    m.preprocess.sorMeanK = detail::jsonInteger<int>(p.at("sor_mean_k"));
    m.preprocess.sorStddevMul = p.at("sor_stddev_mul").get<double>();
    m.preprocess.voxelLeaf = p.at("voxel_leaf").get<double>();
    field = "svm";
    const auto& s = h.at("svm");
    auto kernel = kernelFromName(s.at("kernel").get<std::string>());
    if (!kernel.ok())
      return Error{path, "model header: " + kernel.error().reason, ErrorKind::Format};
    m.params.kernel = kernel.value();
    m.params.gamma = s.at("gamma").get<double>();
    m.params.C = s.at("C").get<double>();
    m.params.degree = detail::jsonInteger<int>(s.at("degree"));
    m.params.coef0 = s.at("coef0").get<double>();
    m.params.balance = s.at("balance").get<bool>();
    m.params.probability = s.at("probability").get<bool>();
    field = "scaling";
    if (!h.at("scaling").is_null()) {
      m.scaling.mean = detail::jsonFloats(h["scaling"].at("mean"));
      m.scaling.scale = detail::jsonFloats(h["scaling"].at("scale"));
      const auto d = static_cast<std::size_t>(m.features.dimension());
      if (m.scaling.mean.size() != d || m.scaling.scale.size() != d)
        return Error{path,
                     "model header: scaling has " + std::to_string(m.scaling.mean.size()) +
                         " entries for " + std::to_string(d) + " features",
                     ErrorKind::Format};
      for (float v : m.scaling.scale)
        if (!(v > 0) || !std::isfinite(v))
          return Error{path, "model header: a scale is not positive", ErrorKind::Format};
    }
    field = "labels";
    if (h.contains("labels") && h["labels"].contains("positive_id")) {
      const auto& l = h["labels"];
      m.positiveLabel = detail::jsonInteger<uint32_t>(l.at("positive_id"));
      for (const auto& v : l.at("negative_ids"))
        m.negativeLabels.push_back(detail::jsonInteger<uint32_t>(v));
      for (const auto& v : l.at("ignore_ids"))
        m.ignoredLabels.push_back(detail::jsonInteger<uint32_t>(v));
      const auto negative = l.at("negative").get<std::vector<std::string>>();
      const auto ignore = l.at("ignore").get<std::vector<std::string>>();
      if (negative.size() != m.negativeLabels.size() || ignore.size() != m.ignoredLabels.size() ||
          m.negativeLabels.empty() || m.negativeLabels.size() > 4096)
        return Error{path, "model header: the class names and ids do not match", ErrorKind::Format};
      m.labelNames[m.positiveLabel] = l.at("positive").get<std::string>();
      for (std::size_t i = 0; i < negative.size(); ++i)
        m.labelNames[m.negativeLabels[i]] = negative[i];
      for (std::size_t i = 0; i < ignore.size(); ++i)
        m.labelNames[m.ignoredLabels[i]] = ignore[i];
    } else if (h.contains("labels") && h["labels"].contains("positive")) {
      const auto name = h["labels"]["positive"].get<std::string>();
      const auto id = LabelSchema::instance().idForName(name);
      if (!id || (*id != kPeduncle && *id != kPepper))
        return Error{path,
                     "model header: the positive class '" + name +
                         "' is not one a model can find (peduncle or pepper)",
                     ErrorKind::Format};
      m.positiveLabel = *id;
    }
    field = "training";
    const auto& t = h.at("training");
    m.training.clouds = t.at("clouds").get<std::vector<std::string>>();
    m.training.points = detail::jsonInteger<std::size_t>(t.at("points"));
    m.training.positives = detail::jsonInteger<std::size_t>(t.at("positives"));
    m.training.available = t.contains("available")
                               ? detail::jsonInteger<std::size_t>(t["available"])
                               : m.training.points;
    m.training.maxSamples = detail::jsonInteger<std::size_t>(t.at("max_samples"));
    m.training.seed = detail::jsonInteger<uint32_t>(t.at("seed"));
    m.training.seconds = t.at("seconds").get<double>();
    m.training.trainAucPr = t.value("train_auc_pr", -1.0);
    m.training.trainAveragePrecision = t.value("train_average_precision", -1.0);
    field = "libsvm_bytes";
    const auto expected = detail::jsonInteger<std::size_t>(h.at("libsvm_bytes"));
    field = "libsvm_fnv1a64";
    const auto checksum = h.at("libsvm_fnv1a64").get<std::string>();
    // The libsvm section, in place: a model file is held once, not copied.
    bytes.erase(0, headerEnd + 1);
    std::string& body = bytes;
    if (body.size() < expected)
      return Error{path,
                   "model is truncated: the header announces " + std::to_string(expected) +
                       " bytes of libsvm model but the file holds " + std::to_string(body.size()),
                   ErrorKind::Format};
    if (body.size() > expected)
      return Error{path,
                   "model has " + std::to_string(body.size() - expected) +
                       " unexpected bytes after its libsvm model",
                   ErrorKind::Format};
    if (hex64(detail::fnv1a64(body)) != checksum)
      return Error{path, "model checksum mismatch: the libsvm section was modified or damaged",
                   ErrorKind::Format};
    if (Status st = m.adopt(std::move(body)); !st.ok())
      return Error{path, st.error().reason,
                   st.error().kind == ErrorKind::Io ? ErrorKind::Io : ErrorKind::Format};
    field = "svm.support_vectors";
    if (s.contains("support_vectors") &&
        detail::jsonInteger<std::size_t>(s["support_vectors"]) != m.supportVectors())
      return Error{path,
                   "model header announces " + s["support_vectors"].dump() +
                       " support vectors, the libsvm model has " +
                       std::to_string(m.supportVectors()),
                   ErrorKind::Format};
  } catch (const std::exception& e) {
    return Error{path, "model header: missing or bad field '" + field + "' (" + e.what() + ")",
                 ErrorKind::Format};
  }
  return m;
}

}  // namespace peduncle::core
