#include "peduncle/ui/MainWindow.h"

#include <malloc.h>

#include <QAction>
#include <QActionGroup>
#include <QApplication>
#include <QCloseEvent>
#include <QDir>
#include <QDockWidget>
#include <QDragEnterEvent>
#include <QDropEvent>
#include <QFileDialog>
#include <QFileInfo>
#include <QLabel>
#include <QMenuBar>
#include <QMessageBox>
#include <QMimeData>
#include <QPushButton>
#include <QScrollArea>
#include <QSettings>
#include <QSpinBox>
#include <QStatusBar>
#include <QStyle>
#include <QTimer>
#include <QToolBar>
#include <QUrl>
#include <algorithm>
#include <cstring>
#include <set>

#include "LoadProgress.h"
#include "RgbdFrameDialog.h"
#include "Scrollable.h"
#include "peduncle/core/cloud/LabelSchema.h"
#include "peduncle/core/features/UnitsCheck.h"
#include "peduncle/core/io/Dataset.h"
#include "peduncle/core/io/LabelSidecar.h"
#include "peduncle/ui/AssistController.h"
#include "peduncle/ui/CloudListPanel.h"
#include "peduncle/ui/CloudView.h"
#include "peduncle/ui/CutPoseController.h"
#include "peduncle/ui/CutPosePanel.h"
#include "peduncle/ui/DetectorController.h"
#include "peduncle/ui/LabelDocument.h"
#include "peduncle/ui/LabelPanel.h"
#include "peduncle/ui/LiveController.h"
#include "peduncle/ui/RegionGrowController.h"
#include "peduncle/ui/ReviewPanel.h"
#include "peduncle/ui/TrainPanel.h"
#include "peduncle/ui/TuningPanel.h"

namespace peduncle::ui {

namespace {
constexpr int kMaxRecent = 10;

/// The width a dock needs to show its page unclipped (its pages scroll vertically only).
int pageWidth(QDockWidget* dock) {
  auto* area = qobject_cast<QScrollArea*>(dock->widget());
  if (!area || !area->widget())
    return 0;
  return area->widget()->minimumSizeHint().width() +
         area->style()->pixelMetric(QStyle::PM_ScrollBarExtent) + 8;
}

/// First start (no saved window state): the 3D view takes most of the window. The cloud list
/// gets a narrow fixed width and the tabbed panels on the right the width the Labels page needs
/// (about 365 px; the view gets the rest: 55 % of a 1200 px window, 66 % of 1600 px). A wider
/// page (Review, Tune: about 430 px) widens the docks when its tab is raised, so no page is
/// clipped. The user's own layout is saved on close and restored after.
void applyFirstStartLayout(QMainWindow* window) {
  auto* clouds = window->findChild<QDockWidget*>("cloudsDock");
  auto* labels = window->findChild<QDockWidget*>("labelsDock");
  if (!clouds || !labels)
    return;
  window->resizeDocks({clouds, labels}, {160, std::max(300, pageWidth(labels))}, Qt::Horizontal);
}

/// A right-hand page raised in a dock narrower than it needs widens the dock.
void widenDocksForTheirPages(QMainWindow* window) {
  for (auto* dock : window->findChildren<QDockWidget*>()) {
    if (dock->objectName() == "cloudsDock")
      continue;
    QObject::connect(dock, &QDockWidget::visibilityChanged, window, [window, dock](bool visible) {
      const int need = pageWidth(dock);
      if (visible && !dock->isFloating() && dock->width() < need)
        window->resizeDocks({dock}, {need}, Qt::Horizontal);
    });
  }
}
const char* kCloudFilter = "Point clouds (*.ply *.pcd *.xyz *.txt *.pts);;All files (*)";

ColourMode modeFromSetting(int v) {
  switch (v) {
    case 1:
      return ColourMode::LabelsOverRgb;
    case 2:
      return ColourMode::Labels;
    default:
      return ColourMode::Rgb;
  }
}

/// Points region growth must not enter: locked classes and hidden ones.
std::vector<bool> blockedPoints(const core::LabeledCloud& cloud, const std::set<uint32_t>& locked,
                                const CloudView& view) {
  const auto& labels = cloud.labels();
  std::vector<bool> blocked(labels.size(), false);
  for (std::size_t i = 0; i < labels.size(); ++i)
    blocked[i] = locked.count(labels[i]) > 0 || !view.isClassVisible(labels[i]);
  return blocked;
}
}  // namespace

MainWindow::MainWindow(QWidget* parent) : QMainWindow(parent) {
  setWindowTitle("Peduncle Studio");
  setAcceptDrops(true);
  m_view = new CloudView(this);
  setCentralWidget(m_view);
  m_loader = new CloudLoadJob(this);
  connect(m_loader, &CloudLoadJob::loaded, this, &MainWindow::onLoaded);
  connect(m_loader, &CloudLoadJob::failed, this, &MainWindow::onFailed);
  connect(m_view, &CloudView::strokeFinished, this, &MainWindow::onStroke);
  connect(m_view, &CloudView::hoveredPoint, this, &MainWindow::onHover);

  buildDocks();
  buildRegionGrow();
  buildDetectorDocks();
  buildCutPoseDock();
  buildLiveMode();
  buildMenus();
  buildAssist();
  buildStatusBar();

  m_autosaveTimer = new QTimer(this);
  connect(m_autosaveTimer, &QTimer::timeout, this, [this] {
    if (m_doc && m_doc->strokesSinceRecovery() > 0)
      autosaveNow();
  });
  restoreSettings();
  updateEditActions();
}

MainWindow::~MainWindow() = default;

void MainWindow::restoreSettings() {
  QSettings settings;
  restoreGeometry(settings.value("window/geometry").toByteArray());
  const bool layoutRestored = restoreState(settings.value("window/state").toByteArray());
  m_view->setPointSize(settings.value("view/pointSize", 2.0).toFloat());
  m_pointSize->setValue(static_cast<int>(m_view->pointSize()));
  m_labelPanel->setBrushRadius(settings.value("tools/brushRadius", 20).toInt());
  m_labelPanel->setOpacity(settings.value("view/labelOpacity", 0.6).toFloat());
  const ColourMode mode = modeFromSetting(settings.value("view/colourMode", 1).toInt());
  m_view->setColourMode(mode);
  m_colourActions.at(mode)->setChecked(true);
  m_labelPanel->setAutosaveSeconds(settings.value("autosave/seconds", 30).toInt());
  m_autosaveStrokes = std::max(1, settings.value("autosave/strokes", 10).toInt());
  m_autosaveTimer->start(m_labelPanel->autosaveSeconds() * 1000);
  if (geometry().width() < 400)
    resize(1280, 860);
  if (!layoutRestored)
    applyFirstStartLayout(this);
  widenDocksForTheirPages(this);
}

void MainWindow::buildMenus() {
  QMenu* file = menuBar()->addMenu("&File");
  QAction* open = file->addAction("&Open...", this, [this] {
    QSettings settings;
    const QStringList paths = QFileDialog::getOpenFileNames(
        this, "Open point clouds", settings.value("lastFolder").toString(), kCloudFilter);
    if (!paths.isEmpty()) {
      settings.setValue("lastFolder", QFileInfo(paths.first()).absolutePath());
      openFiles(paths);
    }
  });
  open->setShortcut(QKeySequence::Open);
  file->addAction("Open &Dataset...", this, [this] {
    QSettings settings;
    const QString path = QFileDialog::getOpenFileName(
        this, "Open dataset manifest", settings.value("lastFolder").toString(),
        "Dataset manifest (manifest.json *.json);;All files (*)");
    if (!path.isEmpty()) {
      settings.setValue("lastFolder", QFileInfo(path).absolutePath());
      openDataset(path);
    }
  });
  QAction* rgbd = file->addAction("Open RGB-D &frame...", this, [this] {
    RgbdFrameDialog dialog(this);
    if (dialog.exec() == QDialog::Accepted)
      openFile(dialog.outputPath());
  });
  rgbd->setObjectName("actionOpenRgbd");
  m_recentMenu = file->addMenu("Open &Recent");
  rebuildRecentMenu();
  file->addSeparator();
  // Save and Save As need an open document (enabled together in updateEditActions).
  m_documentActions = new QActionGroup(this);
  m_documentActions->setExclusionPolicy(QActionGroup::ExclusionPolicy::None);
  QAction* save = file->addAction("&Save labels", this, &MainWindow::saveAll);
  save->setShortcut(QKeySequence::Save);
  save->setObjectName("actionSave");
  m_documentActions->addAction(save);
  QAction* saveAs = file->addAction("Save &As...", this, &MainWindow::saveAs);
  saveAs->setShortcut(QKeySequence("Ctrl+Shift+S"));
  m_documentActions->addAction(saveAs);
  file->addSeparator();
  QAction* next = file->addAction("&Next cloud", this, [this] { stepCloud(1); });
  next->setShortcut(QKeySequence(Qt::Key_PageDown));
  next->setObjectName("actionNextCloud");
  QAction* previous = file->addAction("&Previous cloud", this, [this] { stepCloud(-1); });
  previous->setShortcut(QKeySequence(Qt::Key_PageUp));
  file->addSeparator();
  QAction* quit = file->addAction("&Quit", this, &QWidget::close);
  quit->setShortcut(QKeySequence::Quit);

  QMenu* edit = menuBar()->addMenu("&Edit");
  // With Annotate cut, Ctrl+Z takes back the cut's first click, else the last placement.
  m_undo = edit->addAction("&Undo stroke", this, [this] {
    if (m_view->tool() == Tool::AnnotateCut) {
      if (m_cutPoses->pendingPoint()) {
        m_cutPoses->cancelAnnotation();
        m_view->setAnnotationMarker(std::nullopt);
        showTruth();
      } else if (m_cutPoses->canUndoPlacement()) {
        m_cutPoses->undoPlacement();
        m_view->setAnnotationMarker(std::nullopt);
        statusBar()->showMessage("Cut placement undone", 4000);
      }
      return;
    }
    if (m_doc && !m_view->isStroking())
      m_doc->undo();
  });
  m_undo->setShortcut(QKeySequence::Undo);
  m_undo->setObjectName("actionUndo");
  m_redo = edit->addAction("&Redo stroke", this, [this] {
    if (m_doc && !m_view->isStroking())
      m_doc->redo();
  });
  m_redo->setShortcuts({QKeySequence("Ctrl+Shift+Z"), QKeySequence("Ctrl+Y")});
  m_redo->setObjectName("actionRedo");
  edit->addSeparator();
  edit->addAction("&Fill unlabelled with the current class", this, [this] {
    if (m_doc)
      m_doc->fillUnlabelled(m_labelPanel->currentClass());
  });

  QMenu* viewMenu = menuBar()->addMenu("&View");
  auto* colourGroup = new QActionGroup(this);
  const std::tuple<ColourMode, const char*, const char*> modes[] = {
      {ColourMode::Rgb, "Colour by &RGB", "C"},
      {ColourMode::LabelsOverRgb, "Labels &over RGB", "O"},
      {ColourMode::Labels, "Colour by &label", "Shift+C"},
      {ColourMode::Score, "Colour by &score", "Shift+S"},
      {ColourMode::Outcome, "Colour by o&utcome (TP/FP/FN/TN)", "Shift+O"}};
  for (const auto& [mode, name, key] : modes) {
    QAction* action = viewMenu->addAction(name);
    action->setCheckable(true);
    action->setShortcut(QKeySequence(key));
    colourGroup->addAction(action);
    m_colourActions[mode] = action;
    const ColourMode m = mode;
    connect(action, &QAction::triggered, this, [this, m] { setColourMode(m); });
  }
  // Score and outcome colours need a model's scores (or the cloud's own).
  m_colourActions.at(ColourMode::Score)->setEnabled(false);
  m_colourActions.at(ColourMode::Outcome)->setEnabled(false);
  viewMenu->addSeparator();
  QAction* reset =
      viewMenu->addAction("&First view (sensor or framed)", m_view, &CloudView::resetToFirstView);
  reset->setShortcut(QKeySequence("R"));
  reset->setObjectName("actionFirstView");
  const std::tuple<const char*, const char*, StandardView> views[] = {
      {"&Front view", "F", StandardView::Front},
      {"&Top view", "T", StandardView::Top},
      {"Si&de view", "S", StandardView::Side}};
  for (const auto& [name, key, which] : views) {
    const StandardView v = which;
    QAction* a = viewMenu->addAction(name, this, [this, v] { m_view->setStandardView(v); });
    a->setShortcut(QKeySequence(key));
  }
  QAction* edl = viewMenu->addAction("&Depth shading");
  edl->setCheckable(true);
  edl->setShortcut(QKeySequence("E"));
  edl->setObjectName("actionEyeDome");
  connect(edl, &QAction::toggled, this, [this](bool on) {
    m_view->setEyeDomeLighting(on);
    QSettings().setValue("view/eyeDomeLighting", on);
  });
  if (QSettings().value("view/eyeDomeLighting", false).toBool())
    edl->trigger();
  viewMenu->addSeparator();
  QAction* bigger = viewMenu->addAction(
      "Larger points", this, [this] { m_pointSize->setValue(m_pointSize->value() + 1); });
  bigger->setShortcut(QKeySequence("+"));
  QAction* smaller = viewMenu->addAction(
      "Smaller points", this, [this] { m_pointSize->setValue(m_pointSize->value() - 1); });
  smaller->setShortcut(QKeySequence("-"));
  viewMenu->addSeparator();
  for (QDockWidget* dock : findChildren<QDockWidget*>())
    viewMenu->addAction(dock->toggleViewAction());

  QMenu* tools = menuBar()->addMenu("&Tools");
  auto* toolGroup = new QActionGroup(this);
  const std::tuple<Tool, const char*, const char*> toolDefs[] = {
      {Tool::Navigate, "&Navigate", "Esc"},
      {Tool::Brush, "&Brush", "B"},
      {Tool::Lasso, "&Lasso", "L"},
      {Tool::RegionGrow, "Region &grow", "W"},
      {Tool::AnnotateCut, "Annotate &cut", "K"}};
  for (const auto& [which, name, key] : toolDefs) {
    const Tool t = which;
    QAction* a = tools->addAction(name);
    a->setCheckable(true);
    toolGroup->addAction(a);
    m_toolActions[t] = a;
    if (t == Tool::Navigate) {
      a->setShortcut(QKeySequence(Qt::Key_Escape));
      connect(a, &QAction::triggered, this, &MainWindow::escape);
    } else {
      a->setShortcut(QKeySequence(key));
      connect(a, &QAction::triggered, this, [this, t] { setTool(t); });
    }
  }
  m_toolActions.at(Tool::Navigate)->setChecked(true);
  tools->addSeparator();
  m_toolsMenu = tools;
  m_classesEnd = tools->addSeparator();
  rebuildClassActions();
  QAction* grow = tools->addAction("Larger brush", this, [this] {
    m_labelPanel->setBrushRadius(
        std::max(m_labelPanel->brushRadius() + 1, m_labelPanel->brushRadius() * 5 / 4));
  });
  grow->setShortcut(QKeySequence("]"));
  QAction* shrink = tools->addAction("Smaller brush", this, [this] {
    m_labelPanel->setBrushRadius(
        std::min(m_labelPanel->brushRadius() - 1, m_labelPanel->brushRadius() * 4 / 5));
  });
  shrink->setShortcut(QKeySequence("["));
  QAction* through = tools->addAction("Paint through", this, [this] {
    m_labelPanel->setPaintThrough(!m_labelPanel->paintThrough());
  });
  through->setShortcut(QKeySequence("X"));
  tools->addSeparator();
  QAction* nextCluster =
      tools->addAction("Next review cluster", this, [this] { m_reviewPanel->stepCluster(1); });
  nextCluster->setShortcut(QKeySequence("."));
  QAction* previousCluster =
      tools->addAction("Previous review cluster", this, [this] { m_reviewPanel->stepCluster(-1); });
  previousCluster->setShortcut(QKeySequence(","));
  QAction* applyGrow = tools->addAction("Apply region", this, &MainWindow::applyRegion);
  applyGrow->setShortcuts({QKeySequence(Qt::Key_Return), QKeySequence(Qt::Key_Enter)});

  QToolBar* bar = addToolBar("View");
  bar->setObjectName("viewToolBar");
  for (const auto& [mode, action] : m_colourActions)
    bar->addAction(action);
  bar->addAction(reset);
  bar->addAction(edl);
  bar->addWidget(new QLabel(" Point size "));
  m_pointSize = new QSpinBox;
  m_pointSize->setObjectName("pointSize");
  m_pointSize->setRange(1, 20);
  connect(m_pointSize, qOverload<int>(&QSpinBox::valueChanged), this, [this](int v) {
    m_view->setPointSize(static_cast<float>(v));
    QSettings().setValue("view/pointSize", v);
  });
  bar->addWidget(m_pointSize);
  QToolBar* toolBar = addToolBar("Tools");
  toolBar->setObjectName("toolsToolBar");
  for (const auto& [tool, action] : m_toolActions)
    toolBar->addAction(action);
  toolBar->addSeparator();
  toolBar->addAction(m_undo);
  toolBar->addAction(m_redo);
  toolBar->addAction(save);
}

void MainWindow::rebuildClassActions() {
  // One action per class of the schema in force, with the class's key as its shortcut.
  for (QAction* a : m_classActions)
    delete a;
  m_classActions.clear();
  for (const auto& c : m_schema->classes()) {
    const uint32_t id = c.id;
    auto* a = new QAction(
        id == core::kUnlabelled ? QString("Eraser") : QString::fromStdString(c.display), this);
    connect(a, &QAction::triggered, this, [this, id] { setPaintClass(id); });
    if (!c.key.empty())
      a->setShortcut(QKeySequence(QString::fromStdString(c.key)));
    a->setObjectName(QString("actionPaint_%1").arg(QString::fromStdString(c.name)));
    m_toolsMenu->insertAction(m_classesEnd, a);
    m_classActions.push_back(a);
  }
}

void MainWindow::applySchema(const QString& path, const core::LabeledCloud& cloud) {
  // The dataset's schema for its clouds; else the labels.json beside the cloud; else the
  // paper's. Ids the cloud holds that the schema does not declare get a class of their own.
  std::shared_ptr<const core::LabelSchema> base;
  std::string target;
  std::vector<std::string> ignore;
  if (m_dataset)
    for (const auto& c : m_dataset->clouds)
      if (QFileInfo(QString::fromStdString(c.resolvedPath)).absoluteFilePath() == path) {
        base = m_dataset->schema ? m_dataset->schema : core::LabelSchema::paperShared();
        target = m_dataset->target;
        ignore = m_dataset->ignore;
        break;
      }
  if (!base) {
    auto beside = core::LabelSchema::forCloud(path.toStdString());
    if (beside.ok()) {
      base = std::move(beside).value();
    } else {
      showError("Cannot read the label schema",
                QString::fromStdString(beside.error().message()) +
                    "\n\nThe cloud is shown with the paper's classes.");
      base = core::LabelSchema::paperShared();
    }
  }
  auto roles = base->roles(target, ignore);
  m_roles = roles.ok() ? roles.value() : core::ClassRoles::paper();
  std::vector<uint32_t> ids;
  for (const auto& [id, n] : cloud.labelCounts())
    ids.push_back(id);
  auto schema = std::make_shared<const core::LabelSchema>(base->withIds(ids));
  const bool changed = !m_schema->sameClasses(*schema);
  m_schema = std::move(schema);
  if (changed) {
    m_labelPanel->setSchema(*m_schema);
    rebuildClassActions();
    m_view->setSchema(m_schema);
    m_cloudList->setSchema(m_schema);
  }
  m_reviewPanel->setClasses(m_schema, reviewRoles());
}

void MainWindow::buildDocks() {
  auto* dock = new QDockWidget("Clouds", this);
  dock->setObjectName("cloudsDock");
  m_cloudList = new CloudListPanel(dock);
  connect(m_cloudList, &CloudListPanel::activated, this,
          [this](const QString& path) { openFile(path); });
  dock->setWidget(m_cloudList);
  addDockWidget(Qt::LeftDockWidgetArea, dock);

  auto* labels = new QDockWidget("Labels", this);
  labels->setObjectName("labelsDock");
  m_labelPanel = new LabelPanel(labels);
  labels->setWidget(detail::scrollable(m_labelPanel));
  addDockWidget(Qt::RightDockWidgetArea, labels);
  connect(m_labelPanel, &LabelPanel::currentClassChanged, this, &MainWindow::setPaintClass);
  connect(m_labelPanel, &LabelPanel::lockedChanged, this,
          [this](const std::set<uint32_t>& locked) { m_view->setLockedLabels(locked); });
  connect(m_labelPanel, &LabelPanel::visibilityChanged, m_view, &CloudView::setClassVisible);
  connect(m_labelPanel, &LabelPanel::opacityChanged, this, [this](float o) {
    m_view->setLabelOpacity(o);
    QSettings().setValue("view/labelOpacity", o);
  });
  connect(m_labelPanel, &LabelPanel::brushRadiusChanged, this, [this](int r) {
    m_view->setBrushRadius(r);
    QSettings().setValue("tools/brushRadius", r);
  });
  connect(m_labelPanel, &LabelPanel::paintThroughChanged, m_view, &CloudView::setPaintThrough);
  connect(m_labelPanel, &LabelPanel::fillRequested, this, [this] {
    if (m_doc)
      m_doc->fillUnlabelled(m_labelPanel->currentClass());
  });
  connect(m_labelPanel, &LabelPanel::regionParamsChanged, this, &MainWindow::regrow);
  connect(m_labelPanel, &LabelPanel::applyRegionRequested, this, &MainWindow::applyRegion);
  connect(m_labelPanel, &LabelPanel::cancelRegionRequested, this, &MainWindow::cancelRegion);
  connect(m_labelPanel, &LabelPanel::autosaveSecondsChanged, this, [this](int s) {
    m_autosaveTimer->start(s * 1000);
    QSettings().setValue("autosave/seconds", s);
  });
  m_view->setPaintLabel(m_labelPanel->currentClass());
}

void MainWindow::buildStatusBar() {
  m_statusLabel = new QLabel("Open a cloud with File > Open, or drop one here");
  m_statusLabel->setObjectName("statusLabel");
  m_hoverLabel = new QLabel;
  m_hoverLabel->setObjectName("hoverLabel");
  m_hoverLabel->setMinimumWidth(360);
  m_loadProgress = new LoadProgress;
  connect(m_loader, &CloudLoadJob::progress, m_loadProgress, &LoadProgress::setProgress);
  connect(m_loadProgress, &LoadProgress::cancelRequested, this, [this] {
    m_loader->cancel();
    m_loadProgress->end();
    statusBar()->showMessage("Loading cancelled", 4000);
  });
  statusBar()->addWidget(m_statusLabel, 1);
  statusBar()->addPermanentWidget(m_hoverLabel);
  statusBar()->addPermanentWidget(m_loadProgress);
}

std::shared_ptr<const core::LoadedCloud> MainWindow::current() const {
  return m_doc ? m_doc->shared() : nullptr;
}

QString MainWindow::currentPath() const {
  return m_doc ? m_doc->path() : QString();
}

void MainWindow::openFiles(const QStringList& paths) {
  for (const QString& p : paths)
    addToSession(p);
  if (!paths.isEmpty())
    openFile(paths.first());
}

bool MainWindow::openFile(const QString& given) {
  // One spelling per file (the list, recent files and recovery all key on it).
  const QString path = QFileInfo(given).absoluteFilePath();
  if (m_doc && m_doc->path() == path && m_doc->isDirty()) {
    // Reloading would throw the unsaved labels away: keep the open cloud as it is.
    applyPendingRecovery();
    statusBar()->showMessage(QFileInfo(path).fileName() + " is open with unsaved labels", 4000);
    return true;
  }
  // Unsaved labels of the open cloud are asked about once the new cloud has loaded (onLoaded):
  // a file that turns out unreadable then leaves the open cloud and its strokes as they are.
  addToSession(path);
  m_loadProgress->begin();
  statusBar()->showMessage("Loading " + path);
  m_loader->start(path);
  return true;
}

bool MainWindow::openDataset(const QString& manifestPath) {
  auto dataset = core::loadManifest(manifestPath.toStdString());
  if (!dataset.ok()) {
    showError("Cannot open dataset", QString::fromStdString(dataset.error().message()));
    return false;
  }
  if (m_doc && !maybeSave())
    return false;
  std::vector<CloudListPanel::Entry> entries;
  for (const auto& c : dataset.value().clouds)
    entries.push_back({QString::fromStdString(c.resolvedPath), QString::fromStdString(c.id), c.trip,
                       QString::fromStdString(c.colour)});
  m_cloudList->clear();
  m_cloudList->addEntries(entries);
  std::vector<QString> paths;
  for (const auto& e : entries)
    paths.push_back(e.path);
  m_assist->setDatasetClouds(std::move(paths));
  m_dataset = std::make_shared<core::Dataset>(std::move(dataset).value());
  QStringList splits;
  for (const auto& name : m_dataset->splitNames())
    splits << QString::fromStdString(name);
  m_trainPanel->setSplits(splits);
  m_tuningPanel->setDataset(QFileInfo(manifestPath).absoluteFilePath());
  m_reviewPanel->setDatasetAvailable(true);
  if (!entries.empty())
    openFile(entries.front().path);
  return true;
}

bool MainWindow::isLoading() const {
  return m_loader->isRunning();
}

void MainWindow::onLoaded(const QString& path, std::shared_ptr<core::LoadedCloud> loaded,
                          const SidecarOutcome& sidecar) {
  m_loadProgress->end();
  statusBar()->clearMessage();
  // Unsaved labels (from before the open or painted while it loaded): ask before dropping them.
  if (m_doc && m_doc->path() != path && hasUnsavedWork() && !maybeSave()) {
    statusBar()->showMessage("Kept " + QFileInfo(m_doc->path()).fileName() + " open", 4000);
    return;
  }
  cancelRegion();
  m_assist->setDocument(nullptr);  // what this cloud taught stays for the next
  delete m_doc;
  // The closed cloud's memory goes back to the system. Without this malloc kept it as free
  // blocks in its arenas: over the 30-minute soak the resident set grew by 74 MiB while the
  // bytes in use stayed flat (switching clouds of different sizes fragments the heap).
  malloc_trim(0);
  applySchema(path, loaded->cloud);
  m_doc = new LabelDocument(path, loaded, this);
  m_region->setCloud(m_doc->shared());
  m_doc->setRejectedSidecar(sidecar.kind == SidecarOutcome::Refused);
  connect(m_doc, &LabelDocument::labelsChanged, this, &MainWindow::onLabelsChanged);
  connect(m_doc, &LabelDocument::dirtyChanged, this, &MainWindow::updateTitle);
  connect(m_doc, &LabelDocument::recoveryFailed, this, [this](const QString& error) {
    statusBar()->showMessage("Autosave failed: " + error, 8000);
  });
  m_assist->setDocument(m_doc);
  m_view->setCloud(m_doc->sharedCloud());
  // Units: a cloud in millimetres or centimetres defeats every radius (which are metres).
  {
    const auto units = core::checkUnits(loaded->cloud);
    m_unitsWarning = QString::fromStdString(units.warning);
    if (!units.precision.empty())
      statusBar()->showMessage(
          QFileInfo(path).fileName() + ": " + QString::fromStdString(units.precision), 15000);
    m_unitsShort = QString("looks like %1 (scale %2)")
                       .arg(QString::fromStdString(units.units))
                       .arg(units.suggestedScale);
  }
  if (!m_unitsWarning.isEmpty()) {
    auto* box =
        new QMessageBox(QMessageBox::Warning, "Units",
                        QFileInfo(path).fileName() + ": " + m_unitsWarning, QMessageBox::Ok, this);
    box->setObjectName("unitsWarningDialog");
    box->setAttribute(Qt::WA_DeleteOnClose);
    box->setModal(false);
    box->show();
  }
  // Its cut truth (if a file lies beside it); the previous cloud's cuts are gone.
  {
    QString truthError;
    if (!m_cutPoses->setCloud(path, &truthError))
      showError("Cannot read the cut truth", truthError + "\n\nThe cloud is open without it.");
    onCutsFound();
  }
  // A new cloud: the previous one's scores and outcomes no longer apply (live mode computes
  // the new one's features below).
  m_reviewPanel->clearOpenCloud();
  m_colourActions.at(ColourMode::Score)->setEnabled(loaded->cloud.hasScores());
  m_colourActions.at(ColourMode::Outcome)->setEnabled(false);
  if (m_view->colourMode() == ColourMode::Rgb)
    m_colourActions.at(ColourMode::Rgb)->setChecked(true);
  addRecent(path);
  m_cloudList->setCurrent(path);
  m_cloudList->setLiveCloud(path, m_doc->sharedCloud());
  if (sidecar.kind == SidecarOutcome::Applied)
    statusBar()->showMessage(sidecar.message, 6000);
  if (sidecar.kind == SidecarOutcome::Refused)
    showError("Labels not loaded",
              sidecar.message + "\n\nThe cloud's own labels are shown instead.");

  applyPendingRecovery();
  updateTitle();
  updateStatus();
  updateEditActions();
  if (m_view->tool() == Tool::RegionGrow)
    m_region->prepare();
  scoreOpenCloud();
  if (m_trainPanel->liveMode())
    startLive();
  emit cloudLoaded(path);
}

void MainWindow::onFailed(const QString& path, const QString& message) {
  m_loadProgress->end();
  statusBar()->showMessage("Could not open " + QFileInfo(path).fileName(), 8000);
  showError("Cannot open cloud", message);
  emit loadFailed(path, message);
}

void MainWindow::showError(const QString& title, const QString& message) {
  // Non-blocking dialog: the window (and whatever is open in it) stays usable.
  auto* box = new QMessageBox(QMessageBox::Critical, title, message, QMessageBox::Ok, this);
  box->setObjectName(title == "Cannot open cloud" ? "loadErrorDialog" : "errorDialog");
  box->setAttribute(Qt::WA_DeleteOnClose);
  box->open();
}

void MainWindow::onStroke(const std::vector<uint32_t>& indices) {
  if (!m_doc)
    return;
  m_doc->apply(indices, m_labelPanel->currentClass(), m_labelPanel->lockedClasses());
  m_view->refreshColours(indices);  // every previewed point, changed or not
}

void MainWindow::onLabelsChanged(const std::vector<uint32_t>& indices) {
  m_view->refreshColours(indices);
  m_assist->labelsChanged();
  updateStatus();
  updateEditActions();
  m_cloudList->liveLabelsChanged();  // annotation progress follows the strokes
  if (m_doc->strokesSinceRecovery() >= m_autosaveStrokes)
    autosaveNow();
  if (!m_region->preview().empty())
    regrow();
  m_reviewPanel->labelsChanged();  // outcomes and clusters follow the labels, debounced
  m_live->requestRetrain();
}

void MainWindow::onHover(int64_t index) {
  m_hovered = index;
  if (!m_doc || index < 0 || static_cast<std::size_t>(index) >= m_doc->cloud().size()) {
    m_hoverLabel->clear();
    return;
  }
  const auto& c = m_doc->cloud();
  const auto i = static_cast<std::size_t>(index);
  const Eigen::Vector3f& p = c.positions()[i];
  const core::Rgb& rgb = c.colours()[i];
  const core::LabelClass* cls = m_schema->find(c.labels()[i]);
  QString text =
      QString("#%1  (%2, %3, %4)  %5  RGB %6 %7 %8")
          .arg(index)
          .arg(p.x(), 0, 'f', 4)
          .arg(p.y(), 0, 'f', 4)
          .arg(p.z(), 0, 'f', 4)
          .arg(cls ? QString::fromStdString(cls->display) : QString("label %1").arg(c.labels()[i]))
          .arg(rgb[0])
          .arg(rgb[1])
          .arg(rgb[2]);
  if (c.hasScores())
    text += QString("  score %1").arg(c.scores()[i], 0, 'f', 3);
  m_hoverLabel->setText(text);
}

void MainWindow::setTool(Tool tool) {
  if (tool != Tool::RegionGrow)
    cancelRegion();
  if (tool != Tool::AnnotateCut) {
    m_cutPoses->cancelAnnotation();
    m_view->setAnnotationMarker(std::nullopt);
  }
  m_cutPanel->setAnnotating(tool == Tool::AnnotateCut);
  m_view->setTool(tool);
  m_toolActions.at(tool)->setChecked(true);
  updateEditActions();
  if (tool == Tool::RegionGrow)
    m_region->prepare();
}

void MainWindow::setColourMode(ColourMode mode) {
  m_view->setColourMode(mode);
  m_colourActions.at(mode)->setChecked(true);
  if (mode != ColourMode::Score && mode != ColourMode::Outcome)
    QSettings().setValue("view/colourMode", static_cast<int>(mode));
}

void MainWindow::setPaintClass(uint32_t id) {
  m_labelPanel->setCurrentClass(id);
  m_view->setPaintLabel(id);
  const core::LabelClass* c = m_schema->find(id);
  statusBar()->showMessage(
      QString("Painting %1").arg(c ? QString::fromStdString(c->display) : QString::number(id)),
      2000);
  if (!m_region->preview().empty() && c)
    m_view->showPreview(m_region->preview(), c->colour);
}

void MainWindow::escape() {
  // Esc undoes the innermost thing: a stroke in progress, a region preview, a cut's first
  // click, then the tool.
  if (m_cutPoses->pendingPoint()) {
    m_cutPoses->cancelAnnotation();
    m_view->setAnnotationMarker(std::nullopt);
    return;
  }
  if (m_view->cancelStroke()) {
    setTool(m_view->tool());
    return;
  }
  if (!m_region->preview().empty()) {
    cancelRegion();
    setTool(m_view->tool());
    return;
  }
  setTool(Tool::Navigate);
}

bool MainWindow::saveLabels() {
  if (!m_doc)
    return false;
  QString message, error;
  if (!m_doc->save(&message, &error)) {
    showError("Cannot save labels", error);
    return false;
  }
  statusBar()->showMessage(message, 6000);
  m_cloudList->setCounts(m_doc->path(), m_doc->cloud().labelCounts());
  return true;
}

void MainWindow::saveAs() {
  if (!m_doc)
    return;
  const QString path = QFileDialog::getSaveFileName(this, "Save cloud with labels", m_doc->path(),
                                                    "PLY (*.ply);;PCD (*.pcd)");
  if (path.isEmpty())
    return;
  QString message, error;
  if (!m_doc->saveAs(path, &message, &error)) {
    showError("Cannot save", error);
    return;
  }
  addToSession(path);
  m_cloudList->setCurrent(path);
  addRecent(path);
  statusBar()->showMessage(message, 6000);
  updateTitle();
}

bool MainWindow::maybeSave() {
  return maybeSaveLabels() && maybeSaveTruth();
}

bool MainWindow::hasUnsavedWork() const {
  return (m_doc && m_doc->isDirty()) || m_cutPoses->isTruthDirty();
}

bool MainWindow::maybeSaveLabels() {
  if (!m_doc || !m_doc->isDirty())
    return true;
  QMessageBox box(QMessageBox::Warning, "Unsaved labels",
                  QString("%1 has unsaved labels.").arg(QFileInfo(m_doc->path()).fileName()),
                  QMessageBox::Save | QMessageBox::Discard | QMessageBox::Cancel, this);
  box.setObjectName("unsavedDialog");
  box.setInformativeText("Save them before going on?");
  box.setDefaultButton(QMessageBox::Save);
  switch (box.exec()) {
    case QMessageBox::Save:
      return saveLabels();
    case QMessageBox::Discard:
      m_doc->discardChanges();
      return true;
    default:
      return false;
  }
}

bool MainWindow::stepCloud(int step) {
  if (!m_doc)
    return false;
  const QString next = m_cloudList->neighbour(isLoading() ? m_loader->path() : m_doc->path(), step);
  if (next.isEmpty()) {
    statusBar()->showMessage(step > 0 ? "Last cloud of the list" : "First cloud of the list", 3000);
    return false;
  }
  if (m_doc->isDirty() && !saveLabels())
    return false;
  return openFile(next);
}

bool MainWindow::autosaveNow() {
  if (!m_doc)
    return true;
  QString error;
  if (!m_doc->writeRecovery(&error)) {
    statusBar()->showMessage("Autosave failed: " + error, 8000);
    return false;
  }
  return true;
}

void MainWindow::checkRecovery() {
  // Recovery files of an earlier session become "pending" so that nothing this session does
  // (autosave, a clean close) can overwrite or delete them before the user decides.
  QDir dir(LabelDocument::recoveryFolder());
  for (const QString& f : dir.entryList({"*.labels"}, QDir::Files)) {
    if (m_doc && LabelDocument::recoveryPathFor(m_doc->path()) == dir.filePath(f))
      continue;  // this session's own
    QFile::remove(dir.filePath(f + ".pending"));
    QFile::rename(dir.filePath(f), dir.filePath(f + ".pending"));
  }
  QStringList sources, recoveries, unreadable;
  for (const QString& f : dir.entryList({"*.labels.pending"}, QDir::Files, QDir::Time)) {
    const QString full = dir.filePath(f);
    auto contents = core::readSidecar(full.toStdString());
    if (!contents.ok() || contents.value().source.empty()) {
      // Kept for the user to look at, under a name that is not offered again; said once.
      const QString kept = full.left(full.size() - int(std::strlen(".pending"))) + ".unreadable";
      QFile::remove(kept);
      QFile::rename(full, kept);
      unreadable << QString("%1 (%2)").arg(
          kept, contents.ok() ? QString("it does not name its cloud")
                              : QString::fromStdString(contents.error().reason));
      continue;
    }
    sources << QString::fromStdString(contents.value().source);
    recoveries << full;
  }
  if (!unreadable.isEmpty()) {
    auto* box = new QMessageBox(
        QMessageBox::Warning, "Unreadable recovery files",
        QString("Peduncle Studio did not close normally, but these files of unsaved labels "
                "cannot be read, so their labels cannot be restored:\n\n%1\n\nThe files are "
                "kept as they are.")
            .arg(unreadable.join("\n")),
        QMessageBox::Ok, this);
    box->setObjectName("unreadableRecoveryDialog");
    box->setAttribute(Qt::WA_DeleteOnClose);
    box->open();
  }
  if (sources.isEmpty())
    return;
  auto* box = new QMessageBox(
      QMessageBox::Question, "Restore unsaved labels",
      QString("Peduncle Studio did not close normally. Unsaved labels were kept for:\n\n%1\n\n"
              "Restore them?")
          .arg(sources.join("\n")),
      QMessageBox::NoButton, this);
  box->setObjectName("recoveryDialog");
  QPushButton* restore = box->addButton("Restore", QMessageBox::AcceptRole);
  restore->setObjectName("restoreButton");
  QPushButton* discard = box->addButton("Discard", QMessageBox::DestructiveRole);
  discard->setObjectName("discardButton");
  box->addButton("Later", QMessageBox::RejectRole);  // kept, offered again next time
  box->setAttribute(Qt::WA_DeleteOnClose);
  connect(restore, &QPushButton::clicked, this, [this, sources, recoveries] {
    for (int i = 0; i < sources.size(); ++i)
      m_pendingRecovery[QFileInfo(sources[i]).absoluteFilePath()] = recoveries[i];
    openFiles(sources);
  });
  connect(discard, &QPushButton::clicked, this, [recoveries] {
    for (const QString& f : recoveries)
      QFile::remove(f);
  });
  box->open();
}

void MainWindow::applyPendingRecovery() {
  if (!m_doc)
    return;
  auto pending = m_pendingRecovery.find(m_doc->path());
  if (pending == m_pendingRecovery.end())
    return;
  const QString recovery = pending.value();
  m_pendingRecovery.erase(pending);
  auto labels = core::readSidecarFor(recovery.toStdString(), m_doc->cloud());
  if (!labels.ok()) {
    showError("Cannot restore labels", QString::fromStdString(labels.error().message()));
    return;  // the pending file stays for another try
  }
  // Restored as one undoable step, left unsaved so the user decides.
  const auto& now = m_doc->cloud().labels();
  std::vector<uint32_t> indices, values;
  for (std::size_t i = 0; i < now.size(); ++i)
    if (now[i] != labels.value()[i]) {
      indices.push_back(static_cast<uint32_t>(i));
      values.push_back(labels.value()[i]);
    }
  m_doc->applyEach(indices, values);
  QFile::remove(recovery);  // the labels are in the document; autosave keeps them from now on
  autosaveNow();
  statusBar()->showMessage(
      QString("Restored %1 unsaved label changes; Ctrl+S to keep them").arg(indices.size()), 8000);
}

void MainWindow::updateTitle() {
  if (!m_doc) {
    setWindowTitle("Peduncle Studio");
    return;
  }
  setWindowTitle(QFileInfo(m_doc->path()).fileName() + "[*] - Peduncle Studio");
  setWindowModified(hasUnsavedWork());
}

void MainWindow::updateEditActions() {
  if (!m_undo)
    return;  // before the menus exist
  if (m_view->tool() == Tool::AnnotateCut) {
    m_undo->setText("&Undo cut placement");
    m_undo->setEnabled(m_cutPoses->pendingPoint() || m_cutPoses->canUndoPlacement());
    m_redo->setEnabled(false);
  } else {
    m_undo->setText("&Undo stroke");
    m_undo->setEnabled(m_doc && m_doc->canUndo());
    m_redo->setEnabled(m_doc && m_doc->canRedo());
  }
  m_documentActions->setEnabled(m_doc != nullptr);
}

void MainWindow::updateStatus() {
  if (!m_doc)
    return;
  const auto& cloud = m_doc->cloud();
  const auto& info = m_doc->loaded().info;
  const auto& schema = *m_schema;
  QString text =
      QString("%1   %2 points").arg(QFileInfo(m_doc->path()).fileName()).arg(cloud.size());
  if (info.dropped)
    text += QString(" (%1 NaN dropped)").arg(info.dropped);
  const auto& counts = m_doc->labelCounts();
  m_labelPanel->setCounts(counts);
  for (const auto& c : schema.classes()) {
    auto it = counts.find(c.id);
    text += QString("   %1: %2")
                .arg(QString::fromStdString(c.display))
                .arg(it == counts.end() ? 0 : it->second);
  }
  text += "   |   " + QString::fromStdString(m_view->firstView().description);
  QString tip = QString::fromStdString(m_view->firstView().description) + " (R returns to it)";
  if (!m_unitsWarning.isEmpty()) {
    text += "   |   units: " + m_unitsShort;
    tip += "\n" + m_unitsWarning;
  }
  m_statusLabel->setText(text);
  m_statusLabel->setToolTip(tip);
}

// Region grow: the controller builds the grower once per cloud and grows on workers; the window
// shows the newest preview and applies it to the document.

void MainWindow::buildRegionGrow() {
  m_region = new RegionGrowController(this);
  connect(m_view, &CloudView::seedPicked, this, [this](uint32_t seed) {
    if (m_doc)
      m_region->growFrom(seed, m_labelPanel->regionParams(),
                         blockedPoints(m_doc->cloud(), m_labelPanel->lockedClasses(), *m_view));
  });
  connect(m_region, &RegionGrowController::preparing, this,
          [this] { statusBar()->showMessage("Region grow: estimating normals..."); });
  connect(m_region, &RegionGrowController::unavailable, this, [this] {
    statusBar()->showMessage("Region grow is not available for this cloud", 6000);
  });
  connect(m_region, &RegionGrowController::ready, this, [this] {
    statusBar()->showMessage("Region grow ready: click a point", 3000);
    emit regionGrowReady();
    regrow();  // a seed picked while the grower was being built
  });
  connect(m_region, &RegionGrowController::previewChanged, this, &MainWindow::showRegionPreview);
}

bool MainWindow::isRegionGrowReady() const {
  return m_region->isReady();
}

const std::vector<uint32_t>& MainWindow::regionPreview() const {
  return m_region->preview();
}

void MainWindow::regrow() {
  if (!m_doc || !m_region->isReady() || !m_region->hasSeed())
    return;
  m_region->regrow(m_labelPanel->regionParams(),
                   blockedPoints(m_doc->cloud(), m_labelPanel->lockedClasses(), *m_view));
}

void MainWindow::showRegionPreview(const std::vector<uint32_t>& previous) {
  m_view->refreshColours(previous);
  const auto& region = m_region->preview();
  const core::LabelClass* c = m_schema->find(m_labelPanel->currentClass());
  m_view->showPreview(region, c ? c->colour : core::Rgb{255, 0, 255});
  m_labelPanel->setRegionPreview(static_cast<long long>(region.size()));
  emit regionPreviewChanged(static_cast<int>(region.size()));
}

void MainWindow::applyRegion() {
  if (!m_doc || m_region->preview().empty())
    return;
  const std::vector<uint32_t> region = m_region->takePreview();
  m_labelPanel->setRegionPreview(-1);
  m_doc->apply(region, m_labelPanel->currentClass(), m_labelPanel->lockedClasses());
  m_view->refreshColours(region);
}

void MainWindow::cancelRegion() {
  const std::vector<uint32_t> previous = m_region->cancel();
  if (!previous.empty())
    m_view->refreshColours(previous);
  if (m_labelPanel)
    m_labelPanel->setRegionPreview(-1);
}

QStringList MainWindow::recentFiles() const {
  return QSettings().value("recentFiles").toStringList();
}

void MainWindow::addRecent(const QString& path) {
  const QString absolute = QFileInfo(path).absoluteFilePath();
  QStringList recent = recentFiles();
  recent.removeAll(absolute);
  recent.prepend(absolute);
  while (recent.size() > kMaxRecent)
    recent.removeLast();
  QSettings().setValue("recentFiles", recent);
  rebuildRecentMenu();
}

void MainWindow::rebuildRecentMenu() {
  m_recentMenu->clear();
  const QStringList recent = recentFiles();
  for (const QString& path : recent)
    m_recentMenu->addAction(path, this, [this, path] { openFile(path); });
  m_recentMenu->setEnabled(!recent.isEmpty());
}

void MainWindow::addToSession(const QString& path) {
  m_cloudList->addEntries({{path, QString(), -1, QString()}});
}

void MainWindow::dragEnterEvent(QDragEnterEvent* event) {
  if (event->mimeData()->hasUrls())
    event->acceptProposedAction();
}

void MainWindow::dropEvent(QDropEvent* event) {
  QStringList paths;
  for (const QUrl& url : event->mimeData()->urls())
    if (url.isLocalFile())
      paths << url.toLocalFile();
  if (!paths.isEmpty()) {
    openFiles(paths);
    event->acceptProposedAction();
  }
}

void MainWindow::closeEvent(QCloseEvent* event) {
  if (!maybeSave()) {
    event->ignore();
    return;
  }
  m_loader->cancel();
  m_detector->cancelTraining();
  if (m_doc && !m_doc->isDirty())
    m_doc->removeRecovery();
  QSettings settings;
  settings.setValue("window/geometry", saveGeometry());
  settings.setValue("window/state", saveState());
  QMainWindow::closeEvent(event);
}

}  // namespace peduncle::ui
