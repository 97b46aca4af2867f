#include "peduncle/core/detector/LiveTrainer.h"

#include <algorithm>
#include <chrono>
#include <utility>

#include "peduncle/core/detector/BatchPredictor.h"

namespace peduncle::core {

namespace {

/// What live mode does to the point set: nothing.
PreprocessConfig noPreprocessing() {
  PreprocessConfig p;
  p.sorEnabled = false;
  p.voxelLeaf = 0.0;
  return p;
}

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

LiveTrainer::LiveTrainer(const LabeledCloud& cloud, const DetectorConfig& config,
                         Progress* progress)
    : m_config(liveConfig(config)) {
  if (isCancelled(progress)) {
    m_failure = Error::cancelled();
    return;
  }
  auto features = computeFeatures(cloud, m_config.features, progress);
  if (isCancelled(progress)) {
    m_failure = Error::cancelled();
    return;
  }
  if (!features.ok()) {
    m_failure = features.error();
    return;
  }
  m_features = std::move(features).value();
}

DetectorConfig LiveTrainer::liveConfig(const DetectorConfig& base) {
  // See the header and `peduncle_bench_live --quality` for how these were chosen.
  DetectorConfig c = base;
  c.preprocess = noPreprocessing();
  c.train.svm.kernel = Kernel::Rbf;
  if (c.train.standardise) {
    c.train.svm.gamma = 0.005;
    c.train.svm.C = 1.0;
  } else {
    c.train.svm.gamma = 0.001;
    c.train.svm.C = 10.0;
  }
  c.train.svm.balance = false;
  c.train.svm.probability = false;
  c.train.maxSamples = kDefaultMaxSamples;
  return c;
}

LiveTrainer::Result LiveTrainer::retrain(const std::vector<uint32_t>& labels,
                                         std::size_t maxSamples, Progress* progress) const {
  TrainOptions options = m_config.train;
  options.maxSamples = maxSamples;
  return retrain(labels, options, progress);
}

LiveTrainer::Result LiveTrainer::retrain(const std::vector<uint32_t>& labels,
                                         const TrainOptions& options, Progress* progress) const {
  Result r;
  if (!ready()) {
    r.cancelled = cancelled();
    r.message = r.cancelled ? "the features were cancelled; open the cloud again"
                            : "no features: " + m_failure->reason;
    return r;
  }
  if (labels.size() != size()) {
    r.message = "live training: " + std::to_string(labels.size()) + " labels for " +
                std::to_string(size()) + " points";
    return r;
  }
  if (isCancelled(progress)) {
    r.cancelled = true;
    r.message = "cancelled";
    return r;
  }
  TrainingSet set;
  set.dimension = m_config.features.dimension();
  set.append(m_features, labels);
  r.labelledPoints = set.rows();
  const auto positives = static_cast<std::size_t>(std::count(set.y.begin(), set.y.end(), 1));
  if (positives == 0) {
    r.message = "paint some peduncle points first";
    return r;
  }
  if (positives == set.rows()) {
    r.message = "paint some pepper or other-plant points too";
    return r;
  }

  const auto trainStart = std::chrono::steady_clock::now();
  SubProgress fitting(progress, 0.0, 0.6, "");
  auto model = trainModel(set, m_config.features, m_config.preprocess, options, fitting.get());
  r.trainSeconds = secondsSince(trainStart);
  if (!model.ok() || isCancelled(progress)) {
    r.cancelled = isCancelled(progress) || (!model.ok() && model.error().isCancelled());
    r.message = r.cancelled ? "cancelled" : model.error().reason;
    return r;
  }
  auto shared = std::make_shared<const Model>(std::move(model).value());
  r.trainPoints = shared->training.points;
  r.positives = shared->training.positives;
  r.supportVectors = shared->supportVectors();

  const auto scoreStart = std::chrono::steady_clock::now();
  SubProgress scoring(progress, 0.6, 1.0, "");
  BatchPredictor predictor(*shared);
  auto scores = predictor.decision(m_features, scoring.get());
  r.scoreSeconds = secondsSince(scoreStart);
  if (isCancelled(progress)) {
    r.cancelled = true;
    r.message = "cancelled";
    return r;
  }
  r.scores = std::move(scores);
  r.model = std::move(shared);
  r.trained = true;
  r.message = "trained on " + std::to_string(r.trainPoints) + " points (" +
              std::to_string(r.positives) + " peduncle): " + std::to_string(r.supportVectors) +
              " support vectors";
  reportProgress(progress, 1.0, r.message);
  return r;
}

}  // namespace peduncle::core
