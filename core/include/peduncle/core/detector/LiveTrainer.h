#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "peduncle/core/base/Error.h"
#include "peduncle/core/base/Progress.h"
#include "peduncle/core/detector/DetectorConfig.h"
#include "peduncle/core/detector/Model.h"
#include "peduncle/core/detector/Training.h"
#include "peduncle/core/features/Features.h"

namespace peduncle::core {

/// The app's live mode: after each paint stroke, retrain on the labelled points of the open
/// cloud and re-score every point of it.
///
/// Features are computed once, at construction, for every point of the cloud exactly as it is:
/// live mode scores the points the user sees and paints, so no preprocessing that changes the
/// point set runs (no statistical outlier removal, no voxel grid; the config's `preprocess` is
/// ignored, and a returned model records "sor off, voxel 0"). Open an already cleaned cloud, or
/// clean it first, when the cloud is dense (FPFH cost grows with neighbours per radius).
///
/// Each retrain() reuses core trainModel (libsvm) and BatchPredictor. Its training options are
/// liveConfig(config).train, not the config's own: the paper's RBF (gamma 0.01, C 100) ranks
/// worse within a cloud and keeps 8 times more support vectors, which is what scoring the
/// whole cloud costs (see liveConfig()). The second retrain() overload takes any options.
///
/// Threads: after construction the trainer is immutable; retrain() is const and may run
/// concurrently from several worker threads (each call has its own Progress). The trainer keeps
/// a copy of the features only, not the cloud.
class LiveTrainer {
 public:
  /// The labelled points retrain() uses by default: a stratified sample of at most this many.
  static constexpr std::size_t kDefaultMaxSamples = 5000;

  /// Computes the features of every point of `cloud` once (config.features). `progress`
  /// reports and may cancel; a cancelled or failed trainer is not ready() and every retrain()
  /// returns trained = false with the reason.
  LiveTrainer(const LabeledCloud& cloud, const DetectorConfig& config,
              Progress* progress = nullptr);

  /// Live mode's configuration from `base`: its features and its choice of standardisation
  /// kept, no preprocessing, and RBF parameters for fast retrains: unscaled features gamma
  /// 0.001, C 10; standardised gamma 0.005, C 1; at most kDefaultMaxSamples fitted points.
  /// Chosen with `peduncle_bench_live --quality` (tests/bench/LiveBench.cpp; README): over 12
  /// single-pepper clouds of the paper preset, painted left of the calyx and scored right of
  /// it, a grid of 19 settings. Paper features: the best of the grid, AUC 0.798 against 0.772
  /// for the paper's gamma 0.01, C 100, with 3 support vectors per 100 fitted points instead
  /// of 23. `best` features: AUC 0.828, within 0.003 of the grid's best (gamma 0.02, with twice
  /// the support vectors); unscaled they reach 0.71 at most.
  static DetectorConfig liveConfig(const DetectorConfig& base = {});

  bool ready() const { return !m_failure; }
  /// True when the feature computation was cancelled (failure() has kind Cancelled).
  bool cancelled() const { return m_failure && m_failure->isCancelled(); }
  /// Why the trainer is not ready (a Cancelled error or the feature error); empty when ready.
  const std::optional<Error>& failure() const { return m_failure; }
  /// failure()'s message for a person; empty when ready.
  std::string error() const { return m_failure ? m_failure->message() : std::string(); }
  std::size_t size() const { return static_cast<std::size_t>(m_features.rows()); }
  const FeatureMatrix& features() const { return m_features; }
  /// liveConfig() of the config given at construction: what retrain() trains with.
  const DetectorConfig& config() const { return m_config; }

  struct Result {
    std::vector<float> scores;       ///< one per point of the cloud (empty when not trained)
    std::size_t labelledPoints = 0;  ///< labelled points available (pepper, peduncle, other)
    std::size_t trainPoints = 0;     ///< of them, fitted (at most maxSamples, stratified)
    std::size_t positives = 0;       ///< peduncle points among the fitted ones
    std::size_t supportVectors = 0;
    double trainSeconds = 0, scoreSeconds = 0;
    bool trained = false;
    /// Cancelled through the Progress (or the trainer's features were): decide on this, not on
    /// the message.
    bool cancelled = false;
    std::string message;  ///< for a person: what happened, or why nothing was trained
    /// The model just trained, so the GUI can save it (Model::save) or predict with it.
    std::shared_ptr<const Model> model;
  };

  /// Trains on the points whose label is pepper, peduncle or other plant (`labels` has one
  /// entry per point; 0 and foreign ids are skipped), capped at `maxSamples` (0 = all) by
  /// core stratifiedSample, then scores every point. Needs at least one peduncle and one other
  /// labelled point; otherwise trained = false with a message ("paint some peduncle points
  /// first"). Cancel (through `progress`) is honoured inside libsvm and between scoring blocks:
  /// trained = false, cancelled = true.
  Result retrain(const std::vector<uint32_t>& labels, std::size_t maxSamples = kDefaultMaxSamples,
                 Progress* progress = nullptr) const;
  /// The same with other training options (a tuning panel trying parameters on the cached
  /// features); options.maxSamples caps the fitted points.
  Result retrain(const std::vector<uint32_t>& labels, const TrainOptions& options,
                 Progress* progress = nullptr) const;

 private:
  DetectorConfig m_config;
  FeatureMatrix m_features;
  std::optional<Error> m_failure;
};

}  // namespace peduncle::core
