#include "peduncle/core/detector/ClassProposer.h"

#include <libsvm/svm.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "detector/LibsvmSupport.h"

namespace peduncle::core {

namespace {

using RowMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

constexpr Eigen::Index kBlock = 2048;  ///< rows scored per kernel matrix product

}  // namespace

FeatureConfig ProposerOptions::features() {
  FeatureConfig config;
  config.context = true;
  return config;
}

LabelledRows sampleLabelledRows(const FeatureMatrix& features, const std::vector<uint32_t>& labels,
                                const std::vector<uint32_t>& classes, std::size_t maxPerClass) {
  std::map<uint32_t, std::vector<Eigen::Index>> byClass;
  const Eigen::Index n = std::min<Eigen::Index>(features.rows(), Eigen::Index(labels.size()));
  for (Eigen::Index i = 0; i < n; ++i)
    if (std::find(classes.begin(), classes.end(), labels[std::size_t(i)]) != classes.end())
      byClass[labels[std::size_t(i)]].push_back(i);
  std::vector<Eigen::Index> chosen;
  for (auto& [cls, rows] : byClass) {
    const std::size_t take = maxPerClass ? std::min(maxPerClass, rows.size()) : rows.size();
    for (std::size_t k = 0; k < take; ++k)
      chosen.push_back(rows[k * rows.size() / take]);
  }
  LabelledRows out;
  out.values.resize(Eigen::Index(chosen.size()), features.cols());
  for (std::size_t r = 0; r < chosen.size(); ++r) {
    out.values.row(Eigen::Index(r)) = features.values.row(chosen[r]);
    out.labels.push_back(labels[std::size_t(chosen[r])]);
  }
  return out;
}

/// libsvm's model with the nodes its support vectors point into, and the same model as dense
/// matrices for block scoring.
struct ClassProposer::Svm {
  detail::SparseRows rows;  ///< the model's support vectors point into these
  svm_parameter param{};
  svm_model* model = nullptr;
  RowMatrix sv;            ///< support vectors (standardised), one per row
  Eigen::VectorXf svNorm;  ///< |sv|^2
  RowMatrix pairWeights;   ///< support vector x class pair: its coefficient in that pair's sum
  Eigen::RowVectorXf rho;  ///< per class pair
  std::vector<std::pair<int, int>> pairs;
  ~Svm() {
    if (model)
      svm_free_and_destroy_model(&model);
  }
};

Result<ClassProposer> ClassProposer::train(const std::vector<const LabelledRows*>& sets,
                                           const ProposerOptions& options, Progress* progress) {
  if (progress && progress->cancelled())
    return Error::cancelled();
  Eigen::Index d = -1, n = 0;
  std::map<uint32_t, std::size_t> perClass;
  for (const LabelledRows* s : sets) {
    if (!s || s->rows() == 0)
      continue;
    if (d >= 0 && s->values.cols() != d)
      return Error{"", "labelled rows of different feature dimensions", ErrorKind::Invalid};
    d = s->values.cols();
    n += Eigen::Index(s->rows());
    for (uint32_t l : s->labels)
      ++perClass[l];
  }
  if (perClass.size() < 2)
    return Error{"",
                 "the assist model needs labelled points of at least two classes (got " +
                     std::to_string(perClass.size()) + ")",
                 ErrorKind::Invalid};

  ClassProposer p;
  p.m_trainRows = std::size_t(n);
  // Standardise with the training rows' mean and deviation.
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(d), sq = Eigen::VectorXd::Zero(d);
  for (const LabelledRows* s : sets)
    if (s)
      for (Eigen::Index r = 0; r < Eigen::Index(s->rows()); ++r) {
        const Eigen::VectorXd v = s->values.row(r).cast<double>().transpose();
        sum += v;
        sq += v.cwiseProduct(v);
      }
  p.m_mean.resize(std::size_t(d));
  p.m_scale.resize(std::size_t(d));
  for (Eigen::Index k = 0; k < d; ++k) {
    const double mean = sum[k] / double(n);
    const double var = std::max(0.0, sq[k] / double(n) - mean * mean);
    p.m_mean[std::size_t(k)] = float(mean);
    p.m_scale[std::size_t(k)] = var > 1e-12 ? float(std::sqrt(var)) : 1.0f;
  }

  auto svm = std::make_shared<Svm>();
  svm->rows.reserve(std::size_t(n), std::size_t(d));
  for (const LabelledRows* s : sets)
    if (s)
      for (Eigen::Index r = 0; r < Eigen::Index(s->rows()); ++r)
        svm->rows.add(
            int(d),
            [&](int k) {
              return (double(s->values(r, k)) - p.m_mean[std::size_t(k)]) /
                     p.m_scale[std::size_t(k)];
            },
            double(s->labels[std::size_t(r)]));
  svm->rows.finish();
  svm->param.svm_type = C_SVC;
  svm->param.kernel_type = RBF;
  svm->param.gamma = options.gamma;
  svm->param.C = options.C;
  svm->param.cache_size = 100;
  svm->param.eps = 1e-3;
  svm->param.shrinking = 1;
  auto trained = detail::runSvmTrain(
      svm->rows.problem(), svm->param,
      std::to_string(perClass.size()) + "-class assist SVM on " + std::to_string(n) + " points",
      progress);
  if (!trained.ok())
    return trained.error();
  svm->model = trained.value();

  // The same model, dense: support vectors and, per class pair (i < j), the coefficient of
  // every support vector of class i or j in that pair's decision value.
  const svm_model& m = *svm->model;
  for (int c = 0; c < m.nr_class; ++c)
    p.m_classes.push_back(uint32_t(m.label[c]));
  svm->sv = RowMatrix::Zero(m.l, d);
  for (int r = 0; r < m.l; ++r)
    for (const svm_node* node = m.SV[r]; node->index != -1; ++node)
      svm->sv(r, node->index - 1) = float(node->value);
  svm->svNorm = svm->sv.rowwise().squaredNorm();
  std::vector<int> first(std::size_t(m.nr_class) + 1, 0);
  for (int c = 0; c < m.nr_class; ++c)
    first[std::size_t(c) + 1] = first[std::size_t(c)] + m.nSV[c];
  const int pairs = m.nr_class * (m.nr_class - 1) / 2;
  svm->pairWeights = RowMatrix::Zero(m.l, pairs);
  svm->rho.resize(pairs);
  int k = 0;
  for (int i = 0; i < m.nr_class; ++i)
    for (int j = i + 1; j < m.nr_class; ++j, ++k) {
      for (int s = first[std::size_t(i)]; s < first[std::size_t(i) + 1]; ++s)
        svm->pairWeights(s, k) = float(m.sv_coef[j - 1][s]);
      for (int s = first[std::size_t(j)]; s < first[std::size_t(j) + 1]; ++s)
        svm->pairWeights(s, k) = float(m.sv_coef[i][s]);
      svm->rho[k] = float(m.rho[k]);
      svm->pairs.emplace_back(i, j);
    }
  p.m_svm = std::move(svm);
  return p;
}

std::size_t ClassProposer::supportVectors() const {
  return m_svm ? std::size_t(m_svm->model->l) : 0;
}

std::vector<uint32_t> ClassProposer::propose(const FeatureMatrix& features,
                                             const std::vector<uint32_t>& rows,
                                             Progress* progress) const {
  if (!m_svm || features.cols() != Eigen::Index(m_mean.size()))
    return {};
  const Svm& svm = *m_svm;
  const Eigen::Index d = features.cols();
  const Eigen::Index n = rows.empty() ? features.rows() : Eigen::Index(rows.size());
  const Eigen::Map<const Eigen::RowVectorXf> mean(m_mean.data(), d), scale(m_scale.data(), d);
  const float gamma = float(svm.param.gamma);
  const int nClass = int(m_classes.size());
  std::vector<uint32_t> out(std::size_t(n), 0);
  const Eigen::Index blocks = (n + kBlock - 1) / kBlock;
#pragma omp parallel for schedule(dynamic, 1)
  for (Eigen::Index b = 0; b < blocks; ++b) {
    if (progress && progress->cancelled())
      continue;
    const Eigen::Index begin = b * kBlock, count = std::min(kBlock, n - begin);
    RowMatrix x(count, d);
    for (Eigen::Index r = 0; r < count; ++r) {
      const Eigen::Index row =
          rows.empty() ? begin + r : Eigen::Index(rows[std::size_t(begin + r)]);
      x.row(r) = (features.values.row(row) - mean).cwiseQuotient(scale);
    }
    // Kernel values exp(-gamma |x - s|^2) from |x|^2 + |s|^2 - 2 x.s, one product per block.
    RowMatrix k = -2.0f * (x * svm.sv.transpose());
    const Eigen::VectorXf xNorm = x.rowwise().squaredNorm();
    k.colwise() += xNorm;
    k.rowwise() += svm.svNorm.transpose();
    k = (-gamma * k.array()).exp().matrix();
    const RowMatrix decision = (k * svm.pairWeights).rowwise() - svm.rho;
    std::vector<int> votes(static_cast<std::size_t>(nClass));
    for (Eigen::Index r = 0; r < count; ++r) {
      std::fill(votes.begin(), votes.end(), 0);
      for (std::size_t p = 0; p < svm.pairs.size(); ++p)
        ++votes[std::size_t(decision(r, Eigen::Index(p)) > 0 ? svm.pairs[p].first
                                                             : svm.pairs[p].second)];
      const auto winner = std::max_element(votes.begin(), votes.end()) - votes.begin();
      out[std::size_t(begin + r)] = m_classes[std::size_t(winner)];
    }
    if (progress)
      progress->report(double(b + 1) / double(blocks), "proposing labels");
  }
  if (progress && progress->cancelled())
    return {};
  return out;
}

std::vector<uint32_t> ClassProposer::proposeWithLibsvm(const FeatureMatrix& features,
                                                       const std::vector<uint32_t>& rows) const {
  if (!m_svm || features.cols() != Eigen::Index(m_mean.size()))
    return {};
  const Eigen::Index d = features.cols();
  const Eigen::Index n = rows.empty() ? features.rows() : Eigen::Index(rows.size());
  std::vector<uint32_t> out(std::size_t(n), 0);
  std::vector<svm_node> nodes(std::size_t(d) + 1);
  for (Eigen::Index r = 0; r < n; ++r) {
    const Eigen::Index row = rows.empty() ? r : Eigen::Index(rows[std::size_t(r)]);
    std::size_t used = 0;
    for (Eigen::Index k = 0; k < d; ++k) {
      const double v =
          (double(features.values(row, k)) - m_mean[std::size_t(k)]) / m_scale[std::size_t(k)];
      if (v != 0.0)
        nodes[used++] = {int(k) + 1, v};
    }
    nodes[used] = {-1, 0.0};
    out[std::size_t(r)] = uint32_t(std::lround(svm_predict(m_svm->model, nodes.data())));
  }
  return out;
}

}  // namespace peduncle::core
