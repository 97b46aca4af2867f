#include "peduncle/ui/MainWindow.h"

#include <QAction>
#include <QActionGroup>
#include <QApplication>
#include <QCloseEvent>
#include <QDockWidget>
#include <QDragEnterEvent>
#include <QDropEvent>
#include <QFileDialog>
#include <QFileInfo>
#include <QLabel>
#include <QListWidget>
#include <QMenuBar>
#include <QMessageBox>
#include <QMimeData>
#include <QProgressBar>
#include <QPushButton>
#include <QSettings>
#include <QSpinBox>
#include <QStatusBar>
#include <QToolBar>
#include <QUrl>

#include "peduncle/core/LabelSchema.h"
#include "peduncle/ui/CloudLoadJob.h"
#include "peduncle/ui/CloudView.h"

namespace peduncle::ui {

namespace {
constexpr int kMaxRecent = 10;
const char* kCloudFilter = "Point clouds (*.ply *.pcd *.xyz *.txt *.pts);;All files (*)";
}  // namespace

MainWindow::MainWindow(QWidget* parent) : QMainWindow(parent) {
  setWindowTitle("Peduncle Studio");
  setAcceptDrops(true);
  m_view = new CloudView(this);
  setCentralWidget(m_view);
  m_loader = new CloudLoadJob(this);
  connect(m_loader, &CloudLoadJob::loaded, this, &MainWindow::onLoaded);
  connect(m_loader, &CloudLoadJob::failed, this, &MainWindow::onFailed);
  connect(m_loader, &CloudLoadJob::progress, this, &MainWindow::onProgress);

  buildMenus();
  buildDocks();

  m_statusLabel = new QLabel("Open a cloud with File > Open, or drop one here");
  m_progressBar = new QProgressBar;
  m_progressBar->setRange(0, 1000);
  m_progressBar->setMaximumWidth(220);
  m_progressBar->setVisible(false);
  m_cancelButton = new QPushButton("Cancel");
  m_cancelButton->setVisible(false);
  connect(m_cancelButton, &QPushButton::clicked, this, [this] {
    m_loader->cancel();
    m_progressBar->setVisible(false);
    m_cancelButton->setVisible(false);
    statusBar()->showMessage("Loading cancelled", 4000);
    m_loadingPath.clear();
  });
  statusBar()->addWidget(m_statusLabel, 1);
  statusBar()->addPermanentWidget(m_progressBar);
  statusBar()->addPermanentWidget(m_cancelButton);

  QSettings settings;
  restoreGeometry(settings.value("window/geometry").toByteArray());
  restoreState(settings.value("window/state").toByteArray());
  m_view->setPointSize(settings.value("view/pointSize", 2.0).toFloat());
  m_pointSize->setValue(static_cast<int>(m_view->pointSize()));
  if (geometry().width() < 400)
    resize(1200, 800);
}

MainWindow::~MainWindow() = default;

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
  m_recentMenu = file->addMenu("Open &Recent");
  rebuildRecentMenu();
  file->addSeparator();
  QAction* quit = file->addAction("&Quit", this, &QWidget::close);
  quit->setShortcut(QKeySequence::Quit);

  QMenu* viewMenu = menuBar()->addMenu("&View");
  m_colourGroup = new QActionGroup(this);
  m_colourRgb = viewMenu->addAction("Colour by &RGB");
  m_colourLabels = viewMenu->addAction("Colour by &label");
  for (QAction* a : {m_colourRgb, m_colourLabels}) {
    a->setCheckable(true);
    m_colourGroup->addAction(a);
  }
  m_colourRgb->setChecked(true);
  m_colourRgb->setShortcut(QKeySequence("C"));
  m_colourLabels->setShortcut(QKeySequence("Shift+C"));
  connect(m_colourRgb, &QAction::triggered, this,
          [this] { m_view->setColourMode(ColourMode::Rgb); });
  connect(m_colourLabels, &QAction::triggered, this,
          [this] { m_view->setColourMode(ColourMode::Labels); });
  viewMenu->addSeparator();
  QAction* reset = viewMenu->addAction("&Sensor view", m_view, &CloudView::resetToSensorView);
  reset->setShortcut(QKeySequence("R"));
  reset->setObjectName("actionSensorView");
  QAction* bigger = viewMenu->addAction(
      "Larger points", this, [this] { m_pointSize->setValue(m_pointSize->value() + 1); });
  bigger->setShortcut(QKeySequence("+"));
  QAction* smaller = viewMenu->addAction(
      "Smaller points", this, [this] { m_pointSize->setValue(m_pointSize->value() - 1); });
  smaller->setShortcut(QKeySequence("-"));

  QToolBar* bar = addToolBar("View");
  bar->setObjectName("viewToolBar");
  bar->addAction(m_colourRgb);
  bar->addAction(m_colourLabels);
  bar->addAction(reset);
  bar->addWidget(new QLabel(" Point size "));
  m_pointSize = new QSpinBox;
  m_pointSize->setObjectName("pointSize");
  m_pointSize->setRange(1, 20);
  connect(m_pointSize, qOverload<int>(&QSpinBox::valueChanged), this, [this](int v) {
    m_view->setPointSize(static_cast<float>(v));
    QSettings().setValue("view/pointSize", v);
  });
  bar->addWidget(m_pointSize);
}

void MainWindow::buildDocks() {
  auto* dock = new QDockWidget("Clouds", this);
  dock->setObjectName("cloudsDock");
  m_sessionList = new QListWidget(dock);
  m_sessionList->setObjectName("sessionList");
  connect(m_sessionList, &QListWidget::itemActivated, this,
          [this](QListWidgetItem* item) { openFile(item->data(Qt::UserRole).toString()); });
  dock->setWidget(m_sessionList);
  addDockWidget(Qt::LeftDockWidgetArea, dock);
}

void MainWindow::openFiles(const QStringList& paths) {
  for (const QString& p : paths)
    addToSession(p);
  if (!paths.isEmpty())
    openFile(paths.first());
}

void MainWindow::openFile(const QString& path) {
  addToSession(path);
  m_loadingPath = path;
  m_progressBar->setValue(0);
  m_progressBar->setVisible(true);
  m_cancelButton->setVisible(true);
  statusBar()->showMessage("Loading " + path);
  m_loader->start(path);
}

bool MainWindow::isLoading() const {
  return !m_loadingPath.isEmpty();
}

void MainWindow::onProgress(double fraction, const QString& message) {
  if (m_loadingPath.isEmpty())
    return;
  m_progressBar->setValue(static_cast<int>(fraction * 1000));
  m_progressBar->setFormat(QString("%p%"));
  m_progressBar->setToolTip(message);
}

void MainWindow::onLoaded(const QString& path, std::shared_ptr<core::LoadedCloud> loaded) {
  m_loadingPath.clear();
  m_progressBar->setVisible(false);
  m_cancelButton->setVisible(false);
  statusBar()->clearMessage();
  m_current = loaded;
  m_currentPath = path;
  // The view shares the cloud itself; the LoadedCloud keeps it alive.
  m_view->setCloud(std::shared_ptr<const core::LabeledCloud>(loaded, &loaded->cloud));
  setWindowTitle(QFileInfo(path).fileName() + " - Peduncle Studio");
  addRecent(path);
  for (int i = 0; i < m_sessionList->count(); ++i) {
    QListWidgetItem* item = m_sessionList->item(i);
    QFont f = item->font();
    f.setBold(item->data(Qt::UserRole).toString() == path);
    item->setFont(f);
  }
  updateStatus();
  emit cloudLoaded(path);
}

void MainWindow::onFailed(const QString& path, const QString& message) {
  m_loadingPath.clear();
  m_progressBar->setVisible(false);
  m_cancelButton->setVisible(false);
  statusBar()->showMessage("Could not open " + QFileInfo(path).fileName(), 8000);
  // Non-blocking dialog: the window (and whatever is open in it) stays usable.
  auto* box =
      new QMessageBox(QMessageBox::Critical, "Cannot open cloud", message, QMessageBox::Ok, this);
  box->setObjectName("loadErrorDialog");
  box->setAttribute(Qt::WA_DeleteOnClose);
  box->open();
  emit loadFailed(path, message);
}

void MainWindow::updateStatus() {
  if (!m_current)
    return;
  const auto& cloud = m_current->cloud;
  const auto& info = m_current->info;
  const auto& schema = core::LabelSchema::instance();
  QString text =
      QString("%1   %2 points").arg(QFileInfo(m_currentPath).fileName()).arg(cloud.size());
  if (info.dropped)
    text += QString(" (%1 NaN dropped)").arg(info.dropped);
  const auto counts = cloud.labelCounts();
  for (const auto& c : schema.classes()) {
    auto it = counts.find(c.id);
    text += QString("   %1: %2")
                .arg(QString::fromStdString(c.display))
                .arg(it == counts.end() ? 0 : it->second);
  }
  m_statusLabel->setText(text);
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
  for (int i = 0; i < m_sessionList->count(); ++i)
    if (m_sessionList->item(i)->data(Qt::UserRole).toString() == path)
      return;
  auto* item = new QListWidgetItem(QFileInfo(path).fileName(), m_sessionList);
  item->setData(Qt::UserRole, path);
  item->setToolTip(path);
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
  m_loader->cancel();
  QSettings settings;
  settings.setValue("window/geometry", saveGeometry());
  settings.setValue("window/state", saveState());
  QMainWindow::closeEvent(event);
}

}  // namespace peduncle::ui
