#pragma once

#include <QObject>
#include <QString>
#include <memory>
#include <vector>

#include "peduncle/core/detector/Detector.h"
#include "peduncle/core/detector/NamedConfig.h"

namespace peduncle::ui {

class JobRunner;

/// The detector behind the app's train and review panels: the current model, training (from
/// clouds in memory or on disk) with validation, scoring the open cloud and evaluating a set of
/// clouds. Every job runs on a worker through the same core functions as the CLI; results come
/// back as signals on the GUI thread (one JobRunner per kind of job: a newer job supersedes an
/// older one of its kind). A failed or cancelled training keeps the previous model.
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
  /// without, whole clouds (several labelled) or spatial blocks of the one are held out of the
  /// fit and scored (core::holdOut), and the result line says which.
  void train(std::vector<TrainInput> inputs, const core::DetectorConfig& config,
             std::vector<core::EvaluationInput> validation);
  /// Cancels a running training (emits trainingCancelled); its result is dropped.
  void cancelTraining();
  bool isTraining() const;
  /// Blocks until every job started so far returned (tests). Shutdown (the destructor)
  /// cancels every job first.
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
  /// Training failed (not cancelled): the message is meant for a person.
  void trainingFailed(const QString& message);
  void trainingCancelled();
  void modelChanged();
  void scored(std::shared_ptr<const core::ScoredCloud> scored);
  void evaluated(std::shared_ptr<const core::ModelEvaluation> evaluation);
  void jobFailed(const QString& what, const QString& message);

 private:
  /// Runs `work(progress)` (returning core::Result<T>) on `runner`; `deliver` gets the value,
  /// a failure (not a cancellation) becomes jobFailed(failTitle, message).
  template <typename T, typename Work, typename Deliver>
  void runModelJob(JobRunner* runner, const QString& failTitle, Work work, Deliver deliver);
  std::shared_ptr<const core::Model> m_model;
  JobRunner* m_trainRunner = nullptr;
  JobRunner* m_scoreRunner = nullptr;
  JobRunner* m_evalRunner = nullptr;
};

}  // namespace peduncle::ui

Q_DECLARE_METATYPE(std::shared_ptr<const peduncle::core::ScoredCloud>)
Q_DECLARE_METATYPE(std::shared_ptr<const peduncle::core::ModelEvaluation>)
