// MainWindow's cut-pose parts: the panel, finding the cuts of the open cloud, the poses and the
// truth in the 3D view, and the "annotate cut" tool that builds the truth file.

#include <QDockWidget>
#include <QFileDialog>
#include <QFileInfo>
#include <QMessageBox>
#include <QSettings>
#include <QStatusBar>

#include "Scrollable.h"
#include "peduncle/core/cloud/LabelSchema.h"
#include "peduncle/ui/CloudView.h"
#include "peduncle/ui/CutPoseController.h"
#include "peduncle/ui/CutPosePanel.h"
#include "peduncle/ui/DetectorController.h"
#include "peduncle/ui/LabelDocument.h"
#include "peduncle/ui/MainWindow.h"

namespace peduncle::ui {

void MainWindow::buildCutPoseDock() {
  m_cutPoses = new CutPoseController(this);
  auto* dock = new QDockWidget("Cut poses", this);
  dock->setObjectName("cutPoseDock");
  m_cutPanel = new CutPosePanel(dock);
  dock->setWidget(detail::scrollable(m_cutPanel));
  addDockWidget(Qt::RightDockWidgetArea, dock);
  if (auto* review = findChild<QDockWidget*>("reviewDock"))
    tabifyDockWidget(review, dock);
  if (auto* labels = findChild<QDockWidget*>("labelsDock"))
    labels->raise();

  connect(m_cutPanel, &CutPosePanel::findRequested, this, [this] { findCuts(); });
  connect(m_cutPanel, &CutPosePanel::cancelRequested, m_cutPoses, &CutPoseController::cancel);
  connect(m_cutPanel, &CutPosePanel::loadPepperModelRequested, this, &MainWindow::loadPepperModel);
  connect(m_cutPanel, &CutPosePanel::pepperSelected, this, &MainWindow::selectPepper);
  connect(m_view, &CloudView::pepperClicked, this, &MainWindow::selectPepper);
  connect(m_cutPanel, &CutPosePanel::annotateToggled, this,
          [this](bool on) { setTool(on ? Tool::AnnotateCut : Tool::Navigate); });
  connect(m_cutPanel, &CutPosePanel::undoPlacementRequested, this, [this] {
    m_cutPoses->undoPlacement();
    m_view->setAnnotationMarker(std::nullopt);
  });
  connect(m_cutPanel, &CutPosePanel::saveTruthRequested, this, [this] { saveTruth(); });
  connect(m_view, &CloudView::cutPointPicked, this, &MainWindow::onCutPointPicked);
  connect(m_view, &CloudView::truthCutDragged, this, &MainWindow::onTruthCutDragged);

  connect(m_cutPoses, &CutPoseController::progress, m_cutPanel, &CutPosePanel::setProgress);
  connect(m_cutPoses, &CutPoseController::cutsFound, this, [this] {
    m_cutPanel->setRunning(false);
    onCutsFound();
    emit cutsShown();
  });
  connect(m_cutPoses, &CutPoseController::failed, this, [this](const QString& message) {
    m_cutPanel->setRunning(false);
    m_cutPanel->setResult("No cuts: " + message);
    showError("Cannot find cuts", message);
  });
  connect(m_cutPoses, &CutPoseController::truthChanged, this, &MainWindow::showTruth);
  connect(m_cutPoses, &CutPoseController::dirtyChanged, this, [this] {
    showTruth();
    updateTitle();
  });
}

void MainWindow::loadPepperModel() {
  const QString path = QFileDialog::getOpenFileName(
      this, "Load pepper model", QSettings().value("lastFolder").toString(),
      "Peduncle models (*.pedmodel *.model);;All files (*)");
  if (path.isEmpty())
    return;
  QString error;
  if (!m_cutPoses->loadPepperModel(path, &error)) {
    showError("Cannot load pepper model", error);
    return;
  }
  m_cutPanel->setFruitSource("Fruit: pepper model " + QFileInfo(path).fileName());
}

bool MainWindow::findCuts() {
  const QString title = "Cannot find cuts";
  if (!m_doc) {
    showError(title, "Open a cloud first.");
    return false;
  }
  const auto detector = m_detector->model();
  if (!detector) {
    showError(title,
              "There is no peduncle detector: load one (Train panel > Load model...) or train "
              "one first.");
    return false;
  }
  // The stalk is the schema's target class, the fruit its fruit class (the paper's peduncle
  // and pepper).
  const auto fruit = m_schema->fruitId();
  if (!fruit) {
    showError(title,
              "The cloud's classes have no fruit class to cut from: give one class "
              "\"role\": \"fruit\" in its labels.json or manifest, or name it pepper.");
    return false;
  }
  if (detector->positiveLabel != m_roles.target) {
    showError(title, QString("The loaded model finds %1, not %2: load a %2 detector in the "
                             "Train panel and give a fruit model with Load pepper model... here.")
                         .arg(QString::fromStdString(detector->className(detector->positiveLabel)),
                              QString::fromStdString(m_schema->nameOf(m_roles.target))));
    return false;
  }
  const QString name = QFileInfo(m_doc->path()).fileName();
  if (!m_cutPoses->pepperModel()) {
    const auto counts = m_doc->cloud().labelCounts();
    const auto it = counts.find(*fruit);
    if (it == counts.end() || it->second == 0) {
      showError("No fruit to cut from",
                name +
                    " has no painted pepper points and no pepper model is loaded, so there is no "
                    "fruit to find the peduncles of.\n\nLoad a pepper model (one trained with "
                    "train --target pepper) with Load pepper model... in the Cut poses panel, or "
                    "paint the peppers (class " +
                    QString::fromStdString(m_schema->nameOf(*fruit)) + ") first.");
      return false;
    }
  }
  // A snapshot: painting goes on while the worker estimates.
  core::CutPoseParams params = m_cutPanel->params();
  params.fruitLabel = *fruit;
  params.peduncleLabel = m_roles.target;
  m_cutPoses->findCuts(detector, std::make_shared<const core::LabeledCloud>(m_doc->cloud()), name,
                       params);
  m_cutPanel->setRunning(true);
  m_cutPanel->setResult("Finding cuts...");
  return true;
}

void MainWindow::onCutsFound() {
  const auto cuts = m_cutPoses->cuts();
  static const std::vector<core::PepperPose> kNone;
  const auto& peppers = cuts ? cuts->peppers : kNone;
  m_view->setSelectedPepper(0);
  m_view->setHighlight({}, {});
  m_view->setCutPoses(peppers);
  m_cutPanel->setPoses(peppers, m_cutPoses->evaluation());
  if (!cuts) {
    m_cutPanel->setResult(m_detector->model() ? "Find cuts to estimate the cuts of this cloud."
                                              : "Load or train a detector, then Find cuts.");
  } else {
    int ok = 0;
    for (const auto& p : peppers)
      ok += p.status == core::CutStatus::Ok;
    QString text = QString("%1 pepper(s), %2 with a cut (fruit from %3; scores %4 s, poses %5 ms)")
                       .arg(peppers.size())
                       .arg(ok)
                       .arg(QString::fromStdString(cuts->fruitSource))
                       .arg(cuts->secondsScoring, 0, 'f', 1)
                       .arg(cuts->secondsPoses * 1000.0, 0, 'f', 0);
    const auto results = m_cutPoses->evaluation();
    if (!results.empty()) {
      const auto s = core::summariseCuts(results);
      text += QString("\nAgainst the truth: %1 of %2 cut successfully, median %3 mm, %4 deg")
                  .arg(s.succeeded)
                  .arg(s.counted)
                  .arg(s.medianDistanceMm, 0, 'f', 1)
                  .arg(s.medianAxisDegrees, 0, 'f', 1);
    }
    m_cutPanel->setResult(text);
  }
  showTruth();
}

void MainWindow::showTruth() {
  const auto truth = m_cutPoses->placedTruth();
  m_view->setTruthCuts(truth ? truth->peppers : std::vector<core::PepperTruth>{});
  const QString file = QFileInfo(m_cutPoses->truthPath()).fileName();
  QString text;
  if (!truth)
    text =
        file.isEmpty()
            ? QString("No cloud open.")
            : QString("No truth file (%1) beside this cloud: Annotate cut to make one.").arg(file);
  else
    text = QString("Truth: %1 pepper(s) in %2%3 (drawn in green)")
               .arg(truth->peppers.size())
               .arg(file)
               .arg(m_cutPoses->isTruthDirty() ? ", unsaved edits" : "");
  if (m_cutPoses->pendingPoint())
    text += "\nNow click a point further along the stalk (Esc cancels).";
  m_cutPanel->setTruthState(text, m_cutPoses->canUndoPlacement(), m_cutPoses->isTruthDirty());
  updateEditActions();
}

void MainWindow::selectPepper(int id) {
  const auto cuts = m_cutPoses->cuts();
  if (!cuts)
    return;
  for (const auto& p : cuts->peppers)
    if (p.id == id) {
      std::vector<uint32_t> points = p.fruitPoints;
      points.insert(points.end(), p.peduncleIndices.begin(), p.peduncleIndices.end());
      m_view->setHighlight(std::move(points), {255, 255, 255});
      m_view->setSelectedPepper(id);
      m_view->flyToPepper(id);
      m_cutPanel->selectPepper(id);
      statusBar()->showMessage(
          QString("Pepper %1: %2%3")
              .arg(id)
              .arg(core::cutStatusName(p.status))
              .arg(p.reason.empty() ? QString() : " - " + QString::fromStdString(p.reason)),
          6000);
      return;
    }
}

void MainWindow::onCutPointPicked(uint32_t index) {
  if (!m_doc || index >= m_doc->cloud().size())
    return;
  const Eigen::Vector3f point = m_doc->cloud().positions()[index];
  if (m_cutPoses->addAnnotationPoint(point)) {
    m_view->setAnnotationMarker(std::nullopt);
    cutPlaced("placed");
  } else {
    m_view->setAnnotationMarker(m_cutPoses->pendingPoint());
    statusBar()->showMessage("Cut point set: now click a point further along the stalk", 6000);
  }
  showTruth();
}

void MainWindow::onTruthCutDragged(int truthId, uint32_t index) {
  if (m_doc && index < m_doc->cloud().size() &&
      m_cutPoses->moveCut(truthId, m_doc->cloud().positions()[index])) {
    m_view->setAnnotationMarker(std::nullopt);
    cutPlaced("moved");
  }
  showTruth();  // where the truth is (the drawn disc, if the move did not take)
}

void MainWindow::cutPlaced(const QString& how) {
  statusBar()->showMessage(QString("Cut of true pepper %1 %2; Ctrl+S or Save truth writes %3")
                               .arg(m_cutPoses->lastPlacedId())
                               .arg(how, QFileInfo(m_cutPoses->truthPath()).fileName()),
                           6000);
  m_cutPanel->setPoses(
      m_cutPoses->cuts() ? m_cutPoses->cuts()->peppers : std::vector<core::PepperPose>{},
      m_cutPoses->evaluation());
}

bool MainWindow::saveTruth() {
  QString error;
  if (!m_cutPoses->saveTruth(&error)) {
    showError("Cannot save the cut truth", error);
    return false;
  }
  statusBar()->showMessage("Wrote " + QFileInfo(m_cutPoses->truthPath()).fileName(), 6000);
  showTruth();
  return true;
}

void MainWindow::saveAll() {
  const bool truth = m_cutPoses->isTruthDirty();
  if (truth && !saveTruth())
    return;
  if (!truth || (m_doc && m_doc->isDirty()))
    saveLabels();
}

bool MainWindow::maybeSaveTruth() {
  if (!m_cutPoses->isTruthDirty())
    return true;
  QMessageBox box(
      QMessageBox::Warning, "Unsaved cut truth",
      QString("%1 has unsaved cut annotations.").arg(QFileInfo(m_cutPoses->truthPath()).fileName()),
      QMessageBox::Save | QMessageBox::Discard | QMessageBox::Cancel, this);
  box.setObjectName("unsavedTruthDialog");
  box.setInformativeText("Save them before going on?");
  box.setDefaultButton(QMessageBox::Save);
  switch (box.exec()) {
    case QMessageBox::Save:
      return saveTruth();
    case QMessageBox::Discard:
      m_cutPoses->discardTruthEdits();
      return true;
    default:
      return false;
  }
}

}  // namespace peduncle::ui
