// MainWindow's train, review and live-mode parts: the panels, the detector jobs and what they
// show in the 3D view. The labelling parts are in MainWindow.cpp.

#include <QAction>
#include <QActionGroup>
#include <QDockWidget>
#include <QFileDialog>
#include <QFileInfo>
#include <QSettings>
#include <QStatusBar>
#include <cmath>

#include "Scrollable.h"
#include "peduncle/core/cloud/LabelSchema.h"
#include "peduncle/core/io/CloudIO.h"
#include "peduncle/core/io/Dataset.h"
#include "peduncle/ui/CloudListPanel.h"
#include "peduncle/ui/CloudView.h"
#include "peduncle/ui/DetectorController.h"
#include "peduncle/ui/LabelDocument.h"
#include "peduncle/ui/LabelPanel.h"
#include "peduncle/ui/LiveController.h"
#include "peduncle/ui/MainWindow.h"
#include "peduncle/ui/PrChartView.h"
#include "peduncle/ui/ReviewPanel.h"
#include "peduncle/ui/TrainPanel.h"
#include "peduncle/ui/TuningPanel.h"

namespace peduncle::ui {

void MainWindow::buildDetectorDocks() {
  m_detector = new DetectorController(this);
  auto* trainDock = new QDockWidget("Train", this);
  trainDock->setObjectName("trainDock");
  m_trainPanel = new TrainPanel(trainDock);
  trainDock->setWidget(detail::scrollable(m_trainPanel));
  addDockWidget(Qt::RightDockWidgetArea, trainDock);
  auto* reviewDock = new QDockWidget("Review", this);
  reviewDock->setObjectName("reviewDock");
  m_reviewPanel = new ReviewPanel(reviewDock);
  reviewDock->setWidget(detail::scrollable(m_reviewPanel));
  addDockWidget(Qt::RightDockWidgetArea, reviewDock);
  auto* tuneDock = new QDockWidget("Tune", this);
  tuneDock->setObjectName("tuneDock");
  m_tuningPanel = new TuningPanel(tuneDock);
  tuneDock->setWidget(detail::scrollable(m_tuningPanel));
  addDockWidget(Qt::RightDockWidgetArea, tuneDock);
  if (auto* labels = findChild<QDockWidget*>("labelsDock")) {
    tabifyDockWidget(labels, trainDock);
    tabifyDockWidget(trainDock, tuneDock);
    tabifyDockWidget(tuneDock, reviewDock);
    labels->raise();
  }
  // The tuning grid uses the train panel's preprocessing and features.
  m_tuningPanel->setDetectorConfig(m_trainPanel->config());
  connect(m_trainPanel, &TrainPanel::configEdited, this,
          [this] { m_tuningPanel->setDetectorConfig(m_trainPanel->config()); });
  // A tuning cell: train that setting on the dataset split and apply it to the open cloud.
  connect(m_tuningPanel, &TuningPanel::settingChosen, this,
          [this](core::Kernel kernel, double gamma, double C) {
            m_trainPanel->setSvm(kernel, gamma, C);
            if (m_dataset) {
              m_trainPanel->setSource(TrainPanel::Source::DatasetSplit);
              m_trainPanel->setSplit(m_tuningPanel->split());
            }
            statusBar()->showMessage(QString("Training %1 gamma %2 C %3 from the tuning grid")
                                         .arg(core::kernelName(kernel))
                                         .arg(gamma)
                                         .arg(C),
                                     5000);
            startTraining();
          });

  connect(m_trainPanel, &TrainPanel::trainRequested, this, &MainWindow::startTraining);
  connect(m_trainPanel, &TrainPanel::cancelRequested, m_detector,
          &DetectorController::cancelTraining);
  connect(m_detector, &DetectorController::progress, m_trainPanel, &TrainPanel::setProgress);
  connect(m_detector, &DetectorController::trained, this, &MainWindow::onTrained);
  connect(m_detector, &DetectorController::trainingCancelled, this, [this] {
    m_trainPanel->setRunning(false);
    m_trainPanel->setResult("Training cancelled; the previous model is kept.");
  });
  connect(m_detector, &DetectorController::trainingFailed, this, [this](const QString& message) {
    m_trainPanel->setRunning(false);
    m_trainPanel->setResult("Training failed: " + message);
    showError("Cannot train", message);
  });
  connect(m_detector, &DetectorController::modelChanged, this, [this] {
    m_trainPanel->setModelInfo(m_detector->modelDescription());
    // A dataset evaluation belongs to the model that made it.
    if (m_reviewPanel->evaluationSet() != ReviewPanel::EvaluationSet::OpenCloud)
      m_reviewPanel->setEvaluation(nullptr);
  });
  connect(m_detector, &DetectorController::scored, this, &MainWindow::onScored);
  connect(m_detector, &DetectorController::evaluated, this,
          [this](std::shared_ptr<const core::ModelEvaluation> ev) {
            m_reviewPanel->setEvaluation(std::move(ev));
            emit evaluationShown();
          });
  connect(m_detector, &DetectorController::jobFailed, this, &MainWindow::showError);
  connect(m_trainPanel, &TrainPanel::saveModelRequested, this, [this] {
    const QString path = QFileDialog::getSaveFileName(
        this, "Save model", QSettings().value("lastFolder").toString() + "/model.pedmodel",
        "Peduncle models (*.pedmodel *.model);;All files (*)");
    if (path.isEmpty())
      return;
    QString error;
    if (!m_detector->saveModel(path, &error))
      showError("Cannot save model", error);
    else
      statusBar()->showMessage("Saved " + QFileInfo(path).fileName(), 5000);
  });
  connect(m_trainPanel, &TrainPanel::loadModelRequested, this, [this] {
    const QString path =
        QFileDialog::getOpenFileName(this, "Load model", QSettings().value("lastFolder").toString(),
                                     "Peduncle models (*.pedmodel *.model);;All files (*)");
    if (!path.isEmpty())
      openModel(path);
  });

  connect(m_reviewPanel, &ReviewPanel::evaluateRequested, this, &MainWindow::startEvaluation);
  connect(m_reviewPanel, &ReviewPanel::outcomesChanged, this,
          [this](const std::vector<uint8_t>& codes) {
            m_view->setOutcomes(codes);
            if (auto it = m_colourActions.find(ColourMode::Outcome); it != m_colourActions.end())
              it->second->setEnabled(!codes.empty());
          });
  connect(m_reviewPanel, &ReviewPanel::outcomeShownChanged, m_view, &CloudView::setOutcomeShown);
  connect(m_reviewPanel, &ReviewPanel::showOutcomesRequested, this, [this] {
    if (auto it = m_colourActions.find(ColourMode::Outcome);
        it != m_colourActions.end() && it->second->isEnabled())
      it->second->trigger();
  });
  connect(m_reviewPanel, &ReviewPanel::clusterChosen, this,
          [this](const core::OutcomeCluster& cluster) {
            m_view->setHighlight(cluster.indices, {255, 255, 255});
            m_view->flyTo(cluster.bounds);
          });
  connect(m_reviewPanel, &ReviewPanel::relabelRequested, this,
          [this](const std::vector<uint32_t>& indices, uint32_t label) {
            if (m_doc)  // one undoable step; locked classes stay
              m_doc->apply(indices, label, m_labelPanel->lockedClasses());
            m_view->setHighlight({}, {});
          });
  connect(m_reviewPanel, &ReviewPanel::exportScoredRequested, this, [this] { exportScored(); });
  connect(m_reviewPanel, &ReviewPanel::exportCsvRequested, this, [this] { exportPrCsv(); });
  connect(m_reviewPanel, &ReviewPanel::exportPngRequested, this, [this] { exportChartPng(); });
}

bool MainWindow::openModel(const QString& path) {
  QString error;
  if (!m_detector->loadModel(path, &error)) {
    showError("Cannot load model", error);
    return false;
  }
  const core::Model& m = *m_detector->model();
  core::DetectorConfig config;
  config.features = m.features;
  config.preprocess = m.preprocess;
  config.train.svm = m.params;
  config.train.standardise = m.scaling.enabled();
  config.train.maxSamples = m.training.maxSamples;
  m_trainPanel->setConfig(config);
  m_trainPanel->setResult("Loaded " + QFileInfo(path).fileName());
  statusBar()->showMessage("Model " + QFileInfo(path).fileName() + " loaded", 5000);
  scoreOpenCloud();
  return true;
}

core::ClassRoles MainWindow::reviewRoles() const {
  return m_detector->model() ? m_detector->model()->roles() : m_roles;
}

void MainWindow::startTraining() {
  const core::DetectorConfig config = configWithClasses();
  std::vector<DetectorController::TrainInput> inputs;
  std::vector<core::EvaluationInput> validation;
  const auto source = m_trainPanel->source();
  if (source == TrainPanel::Source::DatasetSplit) {
    if (!m_dataset) {
      showError("Cannot train", "Open a dataset (File > Open Dataset) to train on a split.");
      return;
    }
    const std::string split = m_trainPanel->split().toStdString();
    auto train = m_dataset->subset(split, "train");
    auto test = m_dataset->subset(split, "test");
    if (!train.ok()) {
      showError("Cannot train", QString::fromStdString(train.error().message()));
      return;
    }
    for (const core::DatasetCloud* c : train.value())
      inputs.push_back(
          {QString::fromStdString(c->id), QString::fromStdString(c->resolvedPath), {}});
    if (test.ok())
      for (const core::DatasetCloud* c : test.value())
        validation.push_back({c->resolvedPath, c->colour});
  } else {
    if (!m_doc) {
      showError("Cannot train", QString("Open a cloud and paint some %1 and other points first.")
                                    .arg(QString::fromStdString(m_schema->nameOf(m_roles.target))));
      return;
    }
    // A snapshot of the open cloud: painting goes on while the worker trains.
    inputs.push_back({QFileInfo(m_doc->path()).fileName(), m_doc->path(),
                      std::make_shared<const core::LabeledCloud>(m_doc->cloud())});
    if (source == TrainPanel::Source::SessionClouds)
      for (int row = 0; row < m_cloudList->count(); ++row) {
        const QString path = m_cloudList->pathAt(row);
        if (path != m_doc->path())
          inputs.push_back({QFileInfo(path).fileName(), path, {}});
      }
  }
  m_detector->train(std::move(inputs), config, std::move(validation));  // cancels a running one
  m_trainPanel->setRunning(true);
  m_trainPanel->setResult("Training...");
}

void MainWindow::onTrained(const QString& summary) {
  m_trainPanel->setRunning(false);
  m_trainPanel->setResult(summary);
  statusBar()->showMessage("Trained: scoring the open cloud", 4000);
  scoreOpenCloud();
}

void MainWindow::scoreOpenCloud() {
  if (!m_doc || !m_detector->model())
    return;
  m_detector->score(std::make_shared<const core::LabeledCloud>(m_doc->cloud()),
                    QFileInfo(m_doc->path()).fileName());
}

void MainWindow::onScored(std::shared_ptr<const core::ScoredCloud> scored) {
  if (!m_doc || scored->sourceScores.size() != m_doc->cloud().size())
    return;  // the cloud changed meanwhile
  showScores(scored->sourceScores);
  if (m_reviewPanel->evaluationSet() == ReviewPanel::EvaluationSet::OpenCloud) {
    // The open cloud's evaluation: its labelled points as the model's pipeline sees them.
    core::LabelledScores labelled;
    labelled.append(scored->scores, scored->prepared.cloud.labels(), reviewRoles());
    auto summary = core::summarise(labelled);
    if (summary.ok()) {
      auto ev = std::make_shared<core::ModelEvaluation>();
      ev->overall = std::move(summary).value();
      ev->scores = std::move(labelled);
      m_reviewPanel->setEvaluation(ev);
      emit evaluationShown();
    }
  }
  emit cloudScored();
}

void MainWindow::startEvaluation() {
  if (!m_detector->model()) {
    showError("Cannot evaluate", "Train or load a model first.");
    return;
  }
  const auto set = m_reviewPanel->evaluationSet();
  if (set == ReviewPanel::EvaluationSet::OpenCloud || !m_dataset) {
    scoreOpenCloud();
    return;
  }
  const std::string by = m_reviewPanel->groupBy().toStdString();
  auto group = [&](const core::DatasetCloud& c) {
    return core::evaluationGroup(by, c.id, c.colour, c.trip);
  };
  std::vector<core::EvaluationInput> inputs;
  if (set == ReviewPanel::EvaluationSet::DatasetAll) {
    for (const auto& c : m_dataset->clouds)
      inputs.push_back({c.resolvedPath, group(c)});
  } else {
    const char* which = set == ReviewPanel::EvaluationSet::DatasetTest ? "test" : "train";
    auto subset = m_dataset->subset(m_trainPanel->split().toStdString(), which);
    if (!subset.ok()) {
      showError("Cannot evaluate", QString::fromStdString(subset.error().message()));
      return;
    }
    for (const core::DatasetCloud* c : subset.value())
      inputs.push_back({c->resolvedPath, group(*c)});
  }
  statusBar()->showMessage(QString("Evaluating on %1 clouds...").arg(inputs.size()), 4000);
  m_detector->evaluate(std::move(inputs));
  scoreOpenCloud();  // the 3D view's outcomes are the open cloud's
}

void MainWindow::showScores(const std::vector<float>& scores) {
  m_view->setScoreOverlay(scores);
  m_colourActions.at(ColourMode::Score)->setEnabled(true);
  m_reviewPanel->setClasses(m_schema, reviewRoles());
  m_reviewPanel->setOpenCloud(m_doc->sharedCloud(), scores);
}

// Live mode: the controller computes the open cloud's features once, then retrains and
// re-scores after strokes; the window shows the scores and keeps the model.

void MainWindow::buildLiveMode() {
  m_live = new LiveController(this);
  connect(m_trainPanel, &TrainPanel::liveModeToggled, this, [this](bool on) {
    if (on)
      startLive();
    else
      m_live->stop();
  });
  connect(m_live, &LiveController::preparing, this,
          [this] { statusBar()->showMessage("Live mode: computing features..."); });
  connect(m_live, &LiveController::ready, this,
          [this] { statusBar()->showMessage("Live mode ready", 3000); });
  connect(m_live, &LiveController::failed, this,
          [this](const QString& message) { showError("Live mode", message); });
  connect(m_live, &LiveController::retrained, this,
          [this](std::shared_ptr<const core::LiveTrainer::Result> r, bool first) {
            if (!m_doc)
              return;
            const QString message = QString::fromStdString(r->message);
            if (r->trained && r->scores.size() == m_doc->cloud().size()) {
              showScores(r->scores);
              if (first)  // switch to score colours when the first scores arrive
                setColourMode(ColourMode::Score);
              if (r->model)
                m_detector->setModel(r->model);
            }
            m_trainPanel->setResult("Live: " + message);
            emit liveScored(message);
          });
}

void MainWindow::startLive() {
  m_live->start(m_doc, configWithClasses());
}

core::DetectorConfig MainWindow::configWithClasses() const {
  core::DetectorConfig config = m_trainPanel->config();
  // The classes of the open cloud's schema: its target positive, the ignored ones skipped.
  config.train.positiveLabel = m_roles.target;
  config.train.negativeLabels = m_roles.negatives;
  config.train.ignoredLabels = m_roles.ignored;
  config.train.labelNames = m_schema->modelNames();
  return config;
}

void MainWindow::exportScored() {
  const QString dir = m_doc ? QFileInfo(m_doc->path()).path() : QString();
  const QString path = QFileDialog::getSaveFileName(
      this, "Export scored cloud", dir + "/scored.ply", "PLY (*.ply);;PCD (*.pcd)");
  if (!path.isEmpty() && exportScoredCloud(path))
    statusBar()->showMessage("Wrote " + QFileInfo(path).fileName(), 5000);
}

bool MainWindow::exportScoredCloud(const QString& path) {
  const std::vector<float>& scores = m_reviewPanel->openScores();
  if (!m_doc || scores.size() != m_doc->cloud().size()) {
    showError("Cannot export", "Score the open cloud first (train or load a model).");
    return false;
  }
  // The open cloud's points and labels with the model's score and the prediction at the
  // review threshold (the model's target id / 0 not), as `peduncle predict` writes them.
  core::LabeledCloud cloud = m_doc->cloud();
  cloud.setScores(scores);
  std::vector<uint32_t> predicted(cloud.size(), 0);
  const uint32_t target = m_reviewPanel->roles().target;
  for (std::size_t i = 0; i < cloud.size(); ++i)
    predicted[i] = scores[i] >= m_reviewPanel->threshold() ? target : 0u;
  core::WriteOptions w;
  w.extraFields = {{"predicted", &predicted}};
  if (auto st = core::writeCloud(path.toStdString(), cloud, w); !st.ok()) {
    showError("Cannot export", QString::fromStdString(st.error().message()));
    return false;
  }
  return true;
}

void MainWindow::exportPrCsv() {
  const QString path = QFileDialog::getSaveFileName(
      this, "Export precision-recall CSV", QSettings().value("lastFolder").toString() + "/pr.csv",
      "CSV (*.csv)");
  if (!path.isEmpty() && exportPrCsv(path))
    statusBar()->showMessage("Wrote " + QFileInfo(path).fileName(), 5000);
}

bool MainWindow::exportPrCsv(const QString& path) {
  if (!m_reviewPanel->evaluation()) {
    showError("Cannot export", "Evaluate a model first.");
    return false;
  }
  auto st = core::writePrCsv(path.toStdString(), m_reviewPanel->evaluation()->overall.curve);
  if (!st.ok()) {
    showError("Cannot export", QString::fromStdString(st.error().message()));
    return false;
  }
  return true;
}

void MainWindow::exportChartPng() {
  const QString path = QFileDialog::getSaveFileName(
      this, "Export chart", QSettings().value("lastFolder").toString() + "/pr.png", "PNG (*.png)");
  if (!path.isEmpty() && exportChartPng(path))
    statusBar()->showMessage("Wrote " + QFileInfo(path).fileName(), 5000);
}

bool MainWindow::exportChartPng(const QString& path) {
  QString error;
  if (!m_reviewPanel->chart()->savePng(path, &error, QSize(1000, 750))) {
    showError("Cannot export", error);
    return false;
  }
  return true;
}

}  // namespace peduncle::ui
