#pragma once

#include <QFuture>
#include <QObject>
#include <QString>
#include <memory>
#include <vector>

#include "peduncle/core/detector/Detector.h"
#include "peduncle/core/detector/NamedConfig.h"

namespace peduncle::ui {

/// The detector behind the app's train and review panels: the current model, training (from
/// clouds in memory or on disk) with validation, scoring the open cloud and evaluating a set of
/// clouds. Every job runs on a worker through the same core functions as the CLI; results come
/// back as signals on the GUI thread. A failed or cancelled training keeps the previous model.
class DetectorController : public QObject {
  Q_OBJECT
 public:
  explicit DetectorController(QObject* parent = nullptr);
  ~DetectorController() override;

  std::shared_ptr<const core::Model> model() const { return m_model; }
  QString modelDescription() const;

  /// A cloud to train on: in memory (`cloud`, e.g. the open cloud with unsaved labels) or read
  /// from `path` (with its sidecar labels).
  struct TrainInput {
    QString name;
    QString path;
    std::shared_ptr<const core::LabeledCloud> cloud;
  };
  /// Trains in the background. With `validation` clouds the validation AUC is measured on them;
  /// without, a stratified 25 % of the labelled points are held out of the fit and scored.
  void train(std::vector<TrainInput> inputs, const core::DetectorConfig& config,
             std::vector<core::EvaluationInput> validation);
  void cancelTraining();
  bool isTraining() const { return m_training; }
  /// Blocks until every job started so far finished (shutdown, tests).
  void waitForJobs();

  bool loadModel(const QString& path, QString* error);
  bool saveModel(const QString& path, QString* error) const;
  void setModel(std::shared_ptr<const core::Model> model);

  /// Scores `cloud` with the current model (emits scored).
  void score(std::shared_ptr<const core::LabeledCloud> cloud, const QString& name);
  /// Evaluates the current model on `clouds` (emits evaluated).
  void evaluate(std::vector<core::EvaluationInput> clouds);

 signals:
  void progress(double fraction, const QString& message);
  void trained(const QString& summary);
  void trainingFailed(const QString& message);
  void modelChanged();
  void scored(std::shared_ptr<const core::ScoredCloud> scored);
  void evaluated(std::shared_ptr<const core::ModelEvaluation> evaluation);
  void jobFailed(const QString& what, const QString& message);

 private:
  void track(QFuture<void> job);
  /// Runs `work()` (returning core::Result<T>) on a worker; `deliver` gets the value.
  template <typename T, typename Work, typename Deliver>
  void runModelJob(uint64_t* counter, const QString& failTitle, Work work, Deliver deliver);
  std::shared_ptr<const core::Model> m_model;
  std::shared_ptr<core::Progress> m_trainProgress;
  std::shared_ptr<core::Progress> m_jobProgress;  ///< cancels scoring and evaluation at shutdown
  bool m_training = false;
  uint64_t m_scoreGeneration = 0;
  uint64_t m_evalGeneration = 0;
  std::vector<QFuture<void>> m_jobs;
};

}  // namespace peduncle::ui

Q_DECLARE_METATYPE(std::shared_ptr<const peduncle::core::ScoredCloud>)
Q_DECLARE_METATYPE(std::shared_ptr<const peduncle::core::ModelEvaluation>)
