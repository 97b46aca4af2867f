#include "peduncle/ui/DetectorController.h"

#include <QFileInfo>
#include <chrono>

#include "JobRunner.h"
#include "peduncle/core/cloud/LabelSchema.h"
#include "peduncle/core/eval/Holdout.h"
#include "peduncle/ui/CloudLoadJob.h"

namespace peduncle::ui {

namespace {

/// The app reads every id a cloud holds (its schema's by name, the others by number); the
/// model's roles decide which count, so evaluation does not refuse ids outside the paper's.
core::ReadOptions anyIds() {
  core::ReadOptions r;
  r.validateLabels = false;
  return r;
}

struct TrainOutcome {
  std::shared_ptr<core::Model> model;
  QString summary;
  QString error;
  bool cancelled = false;  ///< stopped through the Progress (error is empty then)
};

TrainOutcome trainWork(const std::vector<DetectorController::TrainInput>& inputs,
                       const core::DetectorConfig& config,
                       const std::vector<core::EvaluationInput>& validation,
                       core::Progress* progress) {
  TrainOutcome out;
  const auto start = std::chrono::steady_clock::now();
  std::vector<core::PreparedCloud> prepared;
  for (std::size_t c = 0; c < inputs.size(); ++c) {
    core::SubProgress sub(progress, 0.6 * double(c) / double(inputs.size()),
                          0.6 * double(c + 1) / double(inputs.size()));
    const auto& in = inputs[c];
    core::Result<core::PreparedCloud> p = core::Error{};
    if (in.cloud) {
      p = core::prepareCloud(*in.cloud, in.name.toStdString(), config.preprocess, config.features,
                             sub.get());
    } else {
      auto loaded = readCloudAndSidecar(in.path, nullptr, nullptr);
      if (!loaded.ok()) {
        out.error = QString::fromStdString(loaded.error().message());
        return out;
      }
      p = core::prepareCloud(loaded.value().cloud, in.name.toStdString(), config.preprocess,
                             config.features, sub.get());
    }
    if (core::isCancelled(progress) || (!p.ok() && p.error().isCancelled())) {
      out.cancelled = true;
      return out;
    }
    if (!p.ok()) {
      out.error = QString::fromStdString(p.error().message());
      return out;
    }
    prepared.push_back(std::move(p).value());
  }
  // Without test clouds, validation holds out whole clouds when several are labelled, else
  // spatial blocks of the one (random points of a cloud are near copies of their neighbours).
  core::Holdout holdout;
  if (validation.empty()) {
    std::vector<core::LabeledCloud*> clouds;
    for (auto& p : prepared)
      clouds.push_back(&p.cloud);
    holdout = core::holdOut(clouds, config.train.roles(), core::HoldoutKind::SpatialBlocks);
  }
  std::vector<const core::PreparedCloud*> fit;
  for (const auto& p : prepared)
    fit.push_back(&p);
  core::SubProgress training(progress, 0.6, validation.empty() ? 0.95 : 0.8);
  auto model = core::trainDetector(fit, config, training.get());
  if (core::isCancelled(progress) || (!model.ok() && model.error().isCancelled())) {
    out.cancelled = true;
    return out;
  }
  if (!model.ok()) {
    QStringList names;
    for (const auto& in : inputs)
      names << in.name;
    out.error = names.join(", ") + ": " + QString::fromStdString(model.error().reason);
    return out;
  }
  out.model = std::make_shared<core::Model>(std::move(model).value());
  const core::Model& m = *out.model;
  QString validationText;
  if (!validation.empty()) {
    core::SubProgress sub(progress, 0.8, 1.0);
    auto ev = core::evaluateModel(m, validation, m.preprocess, sub.get(), nullptr, anyIds());
    validationText = ev.ok() ? QString("Validation AUC %1 on %2 test cloud(s)")
                                   .arg(ev.value().overall.curve.aucPr, 0, 'f', 3)
                                   .arg(validation.size())
                             : "No validation: " + QString::fromStdString(ev.error().reason);
  } else {
    auto summary = core::summarise(core::scoreHeldOut(m, prepared, holdout));
    validationText =
        summary.ok()
            ? QString("Validation AUC %1 on %2 held-out points (%3)")
                  .arg(summary.value().curve.aucPr, 0, 'f', 3)
                  .arg(summary.value().points)
                  .arg(QString::fromStdString(holdout.describe()))
            : QString("no validation (%1)").arg(QString::fromStdString(holdout.describe()));
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  out.summary = QString(
                    "%10. %1 SVM, gamma %2, C %3: %4 points (%5 %11) from %6 cloud(s); "
                    "fit %7 s (total %8 s); %9 support vectors")
                    .arg(core::kernelName(m.params.kernel))
                    .arg(m.params.gamma)
                    .arg(m.params.C)
                    .arg(m.training.points)
                    .arg(m.training.positives)
                    .arg(inputs.size())
                    .arg(m.training.seconds, 0, 'f', 2)
                    .arg(seconds, 0, 'f', 2)
                    .arg(m.supportVectors())
                    .arg(validationText)
                    .arg(QString::fromStdString(m.className(m.positiveLabel)));
  return out;
}

}  // namespace

DetectorController::DetectorController(QObject* parent)
    : QObject(parent),
      m_trainRunner(new JobRunner(this)),
      m_scoreRunner(new JobRunner(this)),
      m_evalRunner(new JobRunner(this)) {
  qRegisterMetaType<std::shared_ptr<const core::ScoredCloud>>();
  qRegisterMetaType<std::shared_ptr<const core::ModelEvaluation>>();
  connect(m_trainRunner, &JobRunner::progress, this, &DetectorController::progress);
}

DetectorController::~DetectorController() {
  for (JobRunner* runner : {m_trainRunner, m_scoreRunner, m_evalRunner})
    runner->shutdown();
}

bool DetectorController::isTraining() const {
  return m_trainRunner->isRunning();
}

void DetectorController::waitForJobs() {
  for (JobRunner* runner : {m_trainRunner, m_scoreRunner, m_evalRunner})
    runner->wait();
}

QString DetectorController::modelDescription() const {
  if (!m_model)
    return "No model";
  const core::Model& m = *m_model;
  return QString("%1 SVM (gamma %2, C %3), features %4, %5 support vectors, trained on %6 points")
      .arg(core::kernelName(m.params.kernel))
      .arg(m.params.gamma)
      .arg(m.params.C)
      .arg(QString::fromStdString(m.features.toList()))
      .arg(m.supportVectors())
      .arg(m.training.points);
}

void DetectorController::train(std::vector<TrainInput> inputs, const core::DetectorConfig& config,
                               std::vector<core::EvaluationInput> validation) {
  cancelTraining();
  m_trainRunner->start(
      [inputs = std::move(inputs), config,
       validation = std::move(validation)](JobRunner::Context& job) {
        return trainWork(inputs, config, validation, job.progress());
      },
      [this](TrainOutcome outcome) {
        if (outcome.cancelled) {
          emit trainingCancelled();
          return;
        }
        if (!outcome.model) {
          emit trainingFailed(outcome.error);
          return;
        }
        m_model = outcome.model;
        emit modelChanged();
        emit trained(outcome.summary);
      });
}

void DetectorController::cancelTraining() {
  if (!m_trainRunner->isRunning())
    return;
  m_trainRunner->abandon();  // reported now: the worker winds down on its own
  emit trainingCancelled();
}

bool DetectorController::loadModel(const QString& path, QString* error) {
  auto model = core::Model::load(path.toStdString());
  if (!model.ok()) {
    if (error)
      *error = QString::fromStdString(model.error().message());
    return false;
  }
  setModel(std::make_shared<core::Model>(std::move(model).value()));
  return true;
}

bool DetectorController::saveModel(const QString& path, QString* error) const {
  if (!m_model) {
    if (error)
      *error = "no model to save: train one first";
    return false;
  }
  auto st = m_model->save(path.toStdString());
  if (!st.ok()) {
    if (error)
      *error = QString::fromStdString(st.error().message());
    return false;
  }
  return true;
}

void DetectorController::setModel(std::shared_ptr<const core::Model> model) {
  m_model = std::move(model);
  emit modelChanged();
}

template <typename T, typename Work, typename Deliver>
void DetectorController::runModelJob(JobRunner* runner, const QString& failTitle, Work work,
                                     Deliver deliver) {
  // Only the newest job of its kind reports; a failure opens the window's error dialog.
  runner->start([work = std::move(work)](JobRunner::Context& job) { return work(job.progress()); },
                [this, failTitle, deliver](core::Result<T> r) {
                  if (!r.ok()) {
                    if (!r.error().isCancelled())
                      emit jobFailed(failTitle, QString::fromStdString(r.error().message()));
                    return;
                  }
                  deliver(std::make_shared<const T>(std::move(r).value()));
                });
}

void DetectorController::score(std::shared_ptr<const core::LabeledCloud> cloud,
                               const QString& name) {
  if (!m_model || !cloud)
    return;
  auto model = m_model;
  runModelJob<core::ScoredCloud>(
      m_scoreRunner, "Cannot score " + name,
      [model, cloud, name](core::Progress* progress) {
        return core::scoreCloud(*model, *cloud, name.toStdString(), progress);
      },
      [this](std::shared_ptr<const core::ScoredCloud> s) { emit scored(std::move(s)); });
}

void DetectorController::evaluate(std::vector<core::EvaluationInput> clouds) {
  if (!m_model)
    return;
  auto model = m_model;
  runModelJob<core::ModelEvaluation>(
      m_evalRunner, "Cannot evaluate",
      [model, clouds = std::move(clouds)](core::Progress* progress) {
        return core::evaluateModel(*model, clouds, model->preprocess, progress, nullptr, anyIds());
      },
      [this](std::shared_ptr<const core::ModelEvaluation> e) { emit evaluated(std::move(e)); });
}

}  // namespace peduncle::ui
