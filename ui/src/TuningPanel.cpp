#include "peduncle/ui/TuningPanel.h"

#include "peduncle/plot/Heatmap.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDir>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QMessageBox>
#include <QProgressBar>
#include <QPushButton>
#include <QScrollArea>
#include <QSpinBox>
#include <QStandardPaths>
#include <QVBoxLayout>

#include <algorithm>
#include <cmath>

#include "peduncle/ui/TuningController.h"

namespace peduncle::ui {

namespace {

const core::Kernel kKernelOrder[] = {core::Kernel::Rbf, core::Kernel::Linear, core::Kernel::Poly,
                                     core::Kernel::Sigmoid};

QString describeCell(const core::TuneCell& cell) {
  QString text = QString::fromUtf8(core::kernelName(cell.kernel));
  if (cell.kernel != core::Kernel::Linear)
    text += QString(" gamma %1").arg(cell.gamma, 0, 'g', 4);
  return text + QString(" C %1").arg(cell.C, 0, 'g', 4);
}

}  // namespace

TuningPanel::TuningPanel(QWidget* parent)
    : QWidget(parent), m_controller(new TuningController(this)) {
  qRegisterMetaType<peduncle::core::Kernel>();
  setObjectName("tuningPanel");
  m_config = core::namedConfig("paper").value();
  m_cacheDir = QStandardPaths::writableLocation(QStandardPaths::CacheLocation) + "/tune";

  auto* outer = new QVBoxLayout(this);
  auto* form = new QFormLayout;
  m_datasetLabel = new QLabel(tr("(no dataset open)"), this);
  m_datasetLabel->setWordWrap(true);
  form->addRow(tr("Dataset"), m_datasetLabel);
  m_split = new QComboBox(this);
  m_split->setObjectName("tuneSplit");
  m_split->setToolTip(tr("The split whose training clouds are tuned on"));
  form->addRow(tr("Split"), m_split);

  auto* kernelRow = new QHBoxLayout;
  for (core::Kernel k : kKernelOrder) {
    auto* box = new QCheckBox(QString::fromUtf8(core::kernelName(k)), this);
    box->setObjectName(QString("tuneKernel_") + core::kernelName(k));
    box->setChecked(k != core::Kernel::Sigmoid);
    connect(box, &QCheckBox::toggled, this, [this] { updateControls(); });
    kernelRow->addWidget(box);
    m_kernelBoxes.emplace_back(k, box);
  }
  kernelRow->addStretch(1);
  form->addRow(tr("Kernels"), kernelRow);

  m_grid = new QComboBox(this);
  m_grid->setObjectName("tuneGrid");
  m_grid->addItem(tr("paper: 16 settings per kernel"), int(GridPreset::Paper));
  m_grid->addItem(tr("libsvm: log2 C -5..15, log2 gamma 3..-15"), int(GridPreset::Libsvm));
  form->addRow(tr("Grid"), m_grid);

  auto* foldRow = new QHBoxLayout;
  m_folds = new QSpinBox(this);
  m_folds->setObjectName("tuneFolds");
  m_folds->setRange(2, 20);
  m_folds->setValue(3);
  m_folds->setToolTip(tr("Cross-validation folds, grouped by cloud"));
  foldRow->addWidget(m_folds);
  m_validate = new QCheckBox(tr("validate on the split's test clouds instead"), this);
  m_validate->setObjectName("tuneValidate");
  connect(m_validate, &QCheckBox::toggled, this, [this] { updateControls(); });
  foldRow->addWidget(m_validate);
  foldRow->addStretch(1);
  form->addRow(tr("Folds"), foldRow);

  m_maxSamples = new QSpinBox(this);
  m_maxSamples->setObjectName("tuneMaxSamples");
  m_maxSamples->setRange(0, 100000000);
  m_maxSamples->setSingleStep(1000);
  m_maxSamples->setSpecialValueText(tr("all"));
  m_maxSamples->setSuffix(tr(" points"));
  m_maxSamples->setToolTip(tr("Cap on fitting points per fit (stratified sample); all = no cap"));
  m_screen = new QSpinBox(this);
  m_screen->setObjectName("tuneScreen");
  m_screen->setRange(0, 100000000);
  m_screen->setSingleStep(500);
  m_screen->setSpecialValueText(tr("no screening"));
  m_screen->setPrefix(tr("screen on "));
  m_screen->setSuffix(tr(" points first"));
  m_screen->setToolTip(
      tr("Successive halving: every cell is first fitted on this many points a fold, and only "
         "the best eighth of the cells (at least 3) again on the full sample; the best cell is "
         "the best of those. The other cells show their screening AUC. Off = every cell on the "
         "full sample"));
  auto* sampleRow = new QHBoxLayout;
  sampleRow->addWidget(m_maxSamples);
  sampleRow->addWidget(m_screen);
  sampleRow->addStretch(1);
  form->addRow(tr("Per fit"), sampleRow);
  outer->addLayout(form);

  auto* runRow = new QHBoxLayout;
  m_run = new QPushButton(tr("Run"), this);
  m_run->setObjectName("tuneRun");
  m_cancel = new QPushButton(tr("Cancel"), this);
  m_cancel->setObjectName("tuneCancel");
  m_progress = new QProgressBar(this);
  m_progress->setRange(0, 1000);
  m_progress->setValue(0);
  m_progress->setFormat(QString());
  runRow->addWidget(m_run);
  runRow->addWidget(m_cancel);
  runRow->addWidget(m_progress, 1);
  outer->addLayout(runRow);
  m_status = new QLabel(this);
  m_status->setObjectName("tuneStatus");
  m_status->setWordWrap(true);
  m_status->setTextInteractionFlags(Qt::TextSelectableByMouse);
  outer->addWidget(m_status);

  auto* scroll = new QScrollArea(this);
  scroll->setWidgetResizable(true);
  scroll->setFrameShape(QFrame::NoFrame);
  auto* maps = new QWidget(scroll);
  maps->setObjectName("tuneHeatMaps");
  m_mapsLayout = new QVBoxLayout(maps);
  m_mapsLayout->setContentsMargins(0, 0, 0, 0);
  m_mapsLayout->addStretch(1);
  scroll->setWidget(maps);
  outer->addWidget(scroll, 1);

  auto* exportRow = new QHBoxLayout;
  m_exportCsv = new QPushButton(tr("Export CSV..."), this);
  m_exportCsv->setObjectName("tuneExportCsv");
  m_exportPng = new QPushButton(tr("Export PNG..."), this);
  m_exportPng->setObjectName("tuneExportPng");
  m_exportPlan = new QPushButton(tr("Export plan for a cluster..."), this);
  m_exportPlan->setObjectName("tuneExportPlan");
  m_exportPlan->setToolTip(
      tr("Write this grid as plan.json and tune.sbatch (one Slurm array task per cell)"));
  m_loadCollected = new QPushButton(tr("Load collected results..."), this);
  m_loadCollected->setObjectName("tuneLoadCollected");
  m_loadCollected->setToolTip(tr("Show the cells a cluster computed from a plan folder"));
  // A row of their own, so the dock keeps its narrow minimum width.
  auto* clusterRow = new QHBoxLayout;
  clusterRow->addWidget(m_exportPlan);
  clusterRow->addWidget(m_loadCollected);
  clusterRow->addStretch(1);
  outer->addLayout(clusterRow);
  exportRow->addStretch(1);
  exportRow->addWidget(m_exportCsv);
  exportRow->addWidget(m_exportPng);
  outer->addLayout(exportRow);

  connect(m_controller, &TuningController::progress, this,
          [this](double f, const QString& message) {
            m_progress->setValue(static_cast<int>(std::lround(std::clamp(f, 0.0, 1.0) * 1000)));
            m_progress->setFormat(message);
          });
  connect(m_controller, &TuningController::rowAdded, this, &TuningPanel::rowAdded);
  connect(m_controller, &TuningController::finished, this, &TuningPanel::runEnded);
  connect(m_run, &QPushButton::clicked, this, &TuningPanel::start);
  connect(m_cancel, &QPushButton::clicked, this, &TuningPanel::cancel);
  connect(m_exportCsv, &QPushButton::clicked, this, &TuningPanel::chooseCsv);
  connect(m_exportPng, &QPushButton::clicked, this, &TuningPanel::choosePng);
  connect(m_exportPlan, &QPushButton::clicked, this, &TuningPanel::choosePlanFolder);
  connect(m_loadCollected, &QPushButton::clicked, this, &TuningPanel::chooseCollected);
  updateStatus(tr("Open a dataset to tune on."));
  updateControls();
}

TuningPanel::~TuningPanel() {
  delete m_controller;  // cancels a run and waits for it, before the widgets go
}

bool TuningPanel::isRunning() const {
  return m_controller->isRunning();
}

const std::vector<core::TuneRow>& TuningPanel::rows() const {
  return m_controller->rows();
}

const std::vector<core::TuneCell>& TuningPanel::cells() const {
  return m_controller->cells();
}

int TuningPanel::runFolds() const {
  return m_controller->runFolds();
}

std::vector<double> TuningPanel::cellMeans() const {
  return m_controller->cellMeans();
}

bool TuningPanel::bestCell(core::TuneCell* cell, double* meanAuc) const {
  return m_controller->bestCell(cell, meanAuc);
}

void TuningPanel::setDataset(const QString& manifestPath) {
  const QString previous = m_split->currentText();
  m_manifestPath = manifestPath;
  m_dataset.reset();
  m_split->clear();
  if (manifestPath.isEmpty()) {
    m_datasetLabel->setText(tr("(no dataset open)"));
    updateStatus(tr("Open a dataset to tune on."));
  } else {
    auto d = core::loadManifest(manifestPath.toStdString());
    if (!d.ok()) {
      m_datasetLabel->setText(QFileInfo(manifestPath).fileName());
      updateStatus(QString::fromStdString(d.error().message()));
    } else {
      m_dataset = std::make_unique<core::Dataset>(std::move(d).value());
      const QString name = QString::fromStdString(m_dataset->name);
      m_datasetLabel->setText(QString("%1 (%2 clouds)")
                                  .arg(name.isEmpty() ? QFileInfo(manifestPath).fileName() : name)
                                  .arg(m_dataset->clouds.size()));
      m_datasetLabel->setToolTip(manifestPath);
      for (const auto& s : m_dataset->splitNames())
        m_split->addItem(QString::fromStdString(s));
      if (m_split->count() == 0)
        updateStatus(tr("The dataset has no splits: add one to its manifest to tune."));
      else
        updateStatus(tr("Ready."));
      const int keep = m_split->findText(previous);
      if (keep >= 0)
        m_split->setCurrentIndex(keep);
    }
  }
  updateControls();
}

void TuningPanel::setDetectorConfig(const core::DetectorConfig& config) {
  m_config = config;
  m_maxSamples->setValue(static_cast<int>(std::min<std::size_t>(
      config.train.maxSamples, static_cast<std::size_t>(m_maxSamples->maximum()))));
}

bool TuningPanel::setSplit(const QString& name) {
  const int i = m_split->findText(name);
  if (i < 0)
    return false;
  m_split->setCurrentIndex(i);
  return true;
}

QString TuningPanel::split() const {
  return m_split->currentText();
}

void TuningPanel::setKernels(const std::vector<core::Kernel>& kernels) {
  for (auto& [k, box] : m_kernelBoxes)
    box->setChecked(std::find(kernels.begin(), kernels.end(), k) != kernels.end());
}

std::vector<core::Kernel> TuningPanel::kernels() const {
  // In the enum's order (linear, poly, rbf, sigmoid): the order the heat maps are shown in.
  std::vector<core::Kernel> out;
  for (core::Kernel k :
       {core::Kernel::Linear, core::Kernel::Poly, core::Kernel::Rbf, core::Kernel::Sigmoid})
    for (const auto& [kernel, box] : m_kernelBoxes)
      if (kernel == k && box->isChecked())
        out.push_back(k);
  return out;
}

void TuningPanel::setGridPreset(GridPreset preset) {
  const int i = m_grid->findData(int(preset));
  if (i >= 0)
    m_grid->setCurrentIndex(i);
}

TuningPanel::GridPreset TuningPanel::gridPreset() const {
  return static_cast<GridPreset>(m_grid->currentData().toInt());
}

void TuningPanel::setGrid(const std::vector<double>& gammas, const std::vector<double>& Cs) {
  m_customGammas = gammas;
  m_customCs = Cs;
  QStringList g, c;
  for (double v : gammas)
    g << QString::number(v, 'g', 4);
  for (double v : Cs)
    c << QString::number(v, 'g', 4);
  const QString text = tr("custom: gamma %1; C %2")
                           .arg(g.isEmpty() ? tr("paper's") : g.join(", "),
                                c.isEmpty() ? tr("paper's") : c.join(", "));
  int i = m_grid->findData(int(GridPreset::Custom));
  if (i < 0) {
    m_grid->addItem(text, int(GridPreset::Custom));
    i = m_grid->count() - 1;
  } else {
    m_grid->setItemText(i, text);
  }
  m_grid->setCurrentIndex(i);
}

void TuningPanel::setFolds(int folds) {
  m_folds->setValue(folds);
}

int TuningPanel::folds() const {
  return m_folds->value();
}

void TuningPanel::setValidateOnTest(bool on) {
  m_validate->setChecked(on);
}

bool TuningPanel::validateOnTest() const {
  return m_validate->isChecked();
}

void TuningPanel::setMaxSamples(std::size_t points) {
  m_maxSamples->setValue(static_cast<int>(
      std::min<std::size_t>(points, static_cast<std::size_t>(m_maxSamples->maximum()))));
}

std::size_t TuningPanel::maxSamples() const {
  return static_cast<std::size_t>(m_maxSamples->value());
}

core::Result<core::TuneOptions> TuningPanel::tuneOptions() const {
  if (!m_dataset)
    return core::Error{
        "", m_manifestPath.isEmpty() ? "no dataset is open" : "the dataset could not be read",
        core::ErrorKind::Invalid};
  const std::string splitName = split().toStdString();
  if (splitName.empty())
    return core::Error{m_dataset->manifestPath, "the dataset has no splits",
                       core::ErrorKind::Invalid};
  const auto ks = kernels();
  if (ks.empty())
    return core::Error{"", "choose at least one kernel", core::ErrorKind::Invalid};
  core::TuneOptions t;
  // The dataset's classes, as training uses them: its target positive, the ignored skipped.
  t.schema = m_dataset->schema ? m_dataset->schema : core::LabelSchema::paperShared();
  auto roles = t.schema->roles(m_dataset->target, m_dataset->ignore);
  if (!roles.ok())
    return roles.error().file.empty()
               ? roles.error().rephrased(m_dataset->manifestPath, roles.error().reason)
               : roles.error();
  t.roles = roles.value();
  t.labelNames = t.schema->modelNames();
  t.preprocess = m_config.preprocess;
  t.features = m_config.features;
  t.standardise = m_config.train.standardise;
  t.balance = m_config.train.svm.balance;
  t.seed = m_config.train.seed;
  t.maxSamples = maxSamples();
  t.screenSamples = static_cast<std::size_t>(m_screen->value());
  t.folds = folds();
  t.threads = m_threads;
  switch (gridPreset()) {
    case GridPreset::Paper:
      t.cells = core::paperGrid(ks);
      break;
    case GridPreset::Libsvm:
      t.cells = core::libsvmGrid(ks);
      break;
    case GridPreset::Custom:
      t.cells = core::customGrid(ks, m_customGammas, m_customCs, {});
      break;
  }
  auto train = m_dataset->subset(splitName, "train");
  if (!train.ok())
    return train.error();
  for (const auto* c : train.value())
    t.train.push_back({c->id, c->resolvedPath});
  if (t.train.empty())
    return core::Error{m_dataset->manifestPath, "split '" + splitName + "' has no train clouds",
                       core::ErrorKind::Invalid};
  if (validateOnTest()) {
    auto test = m_dataset->subset(splitName, "test");
    if (!test.ok())
      return test.error();
    for (const auto* c : test.value())
      t.validation.push_back({c->id, c->resolvedPath});
    if (t.validation.empty())
      return core::Error{m_dataset->manifestPath, "split '" + splitName + "' has no test clouds",
                         core::ErrorKind::Invalid};
  }
  return t;
}

void TuningPanel::start() {
  if (isRunning())
    return;
  auto options = tuneOptions();
  if (!options.ok()) {
    updateStatus(QString::fromStdString(options.error().message()));
    return;
  }
  core::TuneOptions t = std::move(options).value();
  t.cacheDir = m_cacheDir.toStdString();
  QString error;
  if (!m_controller->start(std::move(t), &error)) {
    updateStatus(error);
    return;
  }
  rebuildHeatMaps();
  m_progress->setValue(0);
  m_progress->setFormat(tr("Starting"));
  updateStatus(
      tr("Running: features first, then %1 cells x %2 folds.").arg(cells().size()).arg(runFolds()));
  updateControls();
}

void TuningPanel::cancel() {
  if (!isRunning() || m_controller->isCancelling())
    return;
  m_controller->cancel();
  updateStatus(tr("Cancelling (finished cells are kept)..."));
  updateControls();
}

void TuningPanel::rowAdded(const core::TuneRow& row, int cell) {
  refreshHeatMaps();
  emit rowFinished(static_cast<int>(rows().size()));
  const double mean = cellMeans()[static_cast<std::size_t>(cell)];
  if (!std::isnan(mean))
    emit cellFinished(row.cell.kernel, row.cell.gamma, row.cell.C, mean);
}

void TuningPanel::runEnded(bool cancelled, const QString& error) {
  std::size_t done = 0;
  for (double m : cellMeans())
    done += !std::isnan(m);
  if (cancelled) {
    m_progress->setFormat(tr("Cancelled"));
    updateStatus(tr("Cancelled: %1 of %2 cells finished.").arg(done).arg(cells().size()));
  } else if (!error.isEmpty()) {
    m_progress->setFormat(tr("Failed"));
    updateStatus(tr("Failed: %1").arg(error));
    auto* box =
        new QMessageBox(QMessageBox::Warning, tr("Tuning failed"), error, QMessageBox::Ok, this);
    box->setAttribute(Qt::WA_DeleteOnClose);
    box->open();
  } else {
    m_progress->setValue(m_progress->maximum());
    m_progress->setFormat(tr("Done"));
    std::size_t refitted = 0;
    for (double m : m_controller->candidateMeans())
      refitted += !std::isnan(m);
    QString screened;
    if (refitted < done)
      screened = tr(" Screened: %1 cells refitted on the full sample, the others show their "
                    "screening AUC.")
                     .arg(refitted);
    updateStatus(
        tr("Done: %1 cells, %2 folds.%3").arg(cells().size()).arg(runFolds()).arg(screened));
  }
  updateControls();
  if (!error.isEmpty())
    emit failed(error);
  emit finished(cancelled);
}

void TuningPanel::rebuildHeatMaps() {
  for (auto* map : m_maps)
    delete map;
  m_maps.clear();
  for (const auto& layout : core::tuneHeatmapLayouts(cells())) {
    auto* map = new TuneHeatMap(layout, m_mapsLayout->parentWidget());
    m_mapsLayout->insertWidget(m_mapsLayout->count() - 1, map);
    connect(map, &TuneHeatMap::cellClicked, this, &TuningPanel::settingChosen);
    m_maps.push_back(map);
  }
  refreshHeatMaps();
}

void TuningPanel::refreshHeatMaps() {
  const auto& cellList = cells();
  const int runFolds = this->runFolds();
  const auto means = cellMeans();
  std::vector<std::vector<double>> folds(cellList.size(),
                                         std::vector<double>(std::max(0, runFolds), std::nan("")));
  for (const auto& r : rows())
    for (std::size_t c = 0; c < cellList.size(); ++c)
      if (cellList[c] == r.cell) {
        if (r.fold >= 0 && r.fold < runFolds)
          folds[c][static_cast<std::size_t>(r.fold)] = r.aucPr;
        break;
      }
  // One colour scale over every kernel, as in `peduncle tune`'s heatmap.png.
  double lo = 1, hi = 0;
  for (double m : means)
    if (!std::isnan(m)) {
      lo = std::min(lo, m);
      hi = std::max(hi, m);
    }
  const auto candidates = m_controller->candidateMeans();
  for (auto* map : m_maps)
    map->setResults(means, folds, lo, hi, candidates);
  if (isRunning() && !m_controller->isCancelling()) {
    std::size_t done = 0;
    for (double m : means)
      done += !std::isnan(m);
    updateStatus(tr("Running: %1 of %2 cells finished.").arg(done).arg(cellList.size()));
  }
}

TuneHeatMap* TuningPanel::heatMap(core::Kernel kernel) const {
  for (auto* map : m_maps)
    if (map->kernel() == kernel)
      return map;
  return nullptr;
}

QString TuningPanel::statusText() const {
  return m_status->text();
}

void TuningPanel::updateStatus(const QString& lead) {
  QString text = lead;
  core::TuneCell best;
  double auc = 0;
  if (bestCell(&best, &auc))
    text += tr("  Best so far: %1, mean validation AUC %2.")
                .arg(describeCell(best))
                .arg(auc, 0, 'f', 4);
  m_status->setText(text);
}

void TuningPanel::updateControls() {
  const bool running = isRunning();
  const bool cancelling = running && m_controller->isCancelling();
  bool anyKernel = false;
  for (const auto& [k, box] : m_kernelBoxes) {
    anyKernel = anyKernel || box->isChecked();
    box->setEnabled(!running);
  }
  m_run->setEnabled(!running && m_dataset && m_split->count() > 0 && anyKernel);
  m_cancel->setEnabled(running && !cancelling);
  m_split->setEnabled(!running);
  m_grid->setEnabled(!running);
  m_folds->setEnabled(!running && !m_validate->isChecked());
  m_validate->setEnabled(!running);
  m_maxSamples->setEnabled(!running);
  m_screen->setEnabled(!running);
  m_exportCsv->setEnabled(!rows().empty() || !m_maps.empty());
  m_exportPng->setEnabled(!m_maps.empty());
  m_exportPlan->setEnabled(!running && m_dataset && m_split->count() > 0 && anyKernel);
  m_loadCollected->setEnabled(!running);
}

bool TuningPanel::exportPlan(const QString& planDir, QString* error) {
  auto options = tuneOptions();
  if (!options.ok()) {
    if (error)
      *error = QString::fromStdString(options.error().message());
    return false;
  }
  if (!options.value().labelNames.empty() || !m_dataset->target.empty() ||
      !m_dataset->ignore.empty()) {
    // A plan's cells run from plan.json, which records no classes yet (as `tune --plan`).
    if (error)
      *error =
          tr("A plan runs the paper's classes only; this dataset declares its own classes "
             "or roles: run the sweep here instead.");
    return false;
  }
  core::TunePlan plan;
  plan.options = std::move(options).value();
  plan.options.threads = 0;
  plan.dataset = m_manifestPath.toStdString();
  plan.split = split().toStdString();
  auto st = core::writeTunePlan(planDir.toStdString(), plan);
  if (!st.ok()) {
    if (error)
      *error = QString::fromStdString(st.error().message());
    return false;
  }
  updateStatus(tr("Wrote a plan of %1 cells to %2: run `sbatch %2/tune.sbatch` on the "
                  "cluster, then Load collected results.")
                   .arg(plan.options.cells.size())
                   .arg(QDir::toNativeSeparators(planDir)));
  return true;
}

QString TuningPanel::showPlanSettings(const core::TunePlan& plan) {
  const auto& o = plan.options;
  std::vector<core::Kernel> ks;
  std::vector<double> gammas, Cs;
  auto add = [](std::vector<double>& list, double v) {
    if (std::find(list.begin(), list.end(), v) == list.end())
      list.push_back(v);
  };
  for (const auto& c : o.cells) {
    if (std::find(ks.begin(), ks.end(), c.kernel) == ks.end())
      ks.push_back(c.kernel);
    if (c.kernel != core::Kernel::Linear)
      add(gammas, c.gamma);
    add(Cs, c.C);
  }
  setKernels(ks);
  const auto ordered = kernels();  // the grids are built in this order
  if (core::paperGrid(ordered) == o.cells)
    setGridPreset(GridPreset::Paper);
  else if (core::libsvmGrid(ordered) == o.cells)
    setGridPreset(GridPreset::Libsvm);
  else
    setGrid(gammas, Cs);
  setValidateOnTest(!o.validation.empty());
  setFolds(std::clamp(o.folds, m_folds->minimum(), m_folds->maximum()));
  setMaxSamples(o.maxSamples);
  if (!plan.split.empty())
    setSplit(QString::fromStdString(plan.split));
  if (!plan.dataset.empty() &&
      QFileInfo(QString::fromStdString(plan.dataset)).canonicalFilePath() !=
          QFileInfo(m_manifestPath).canonicalFilePath())
    return tr(" The plan tuned on %1, not the open dataset.")
        .arg(QDir::toNativeSeparators(QString::fromStdString(plan.dataset)));
  return {};
}

bool TuningPanel::loadCollected(const QString& planDir, QString* error) {
  core::PlanStatus status;
  core::TunePlan plan;
  if (!m_controller->loadCollected(planDir, &status, error, &plan))
    return false;
  const QString note = showPlanSettings(plan);
  rebuildHeatMaps();
  m_progress->setValue(static_cast<int>(
      status.tasks ? std::lround(1000.0 * double(status.done.size()) / double(status.tasks)) : 0));
  m_progress->setFormat(tr("%1 of %2 cells collected").arg(status.done.size()).arg(status.tasks));
  if (status.complete())
    updateStatus(tr("Collected all %1 cells from %2.")
                     .arg(status.tasks)
                     .arg(QDir::toNativeSeparators(planDir)) +
                 note);
  else
    updateStatus(tr("Collected %1 of %2 cells (%3).")
                     .arg(status.done.size())
                     .arg(status.tasks)
                     .arg(QString::fromStdString(status.describe())) +
                 note);
  updateControls();
  return true;
}

void TuningPanel::choosePlanFolder() {
  const QString dir =
      QFileDialog::getExistingDirectory(this, tr("Folder for the cluster plan"), QString());
  QString error;
  if (!dir.isEmpty() && !exportPlan(dir, &error))
    QMessageBox::warning(this, tr("Export plan"), error);
}

void TuningPanel::chooseCollected() {
  const QString dir =
      QFileDialog::getExistingDirectory(this, tr("Plan folder with collected cells"), QString());
  QString error;
  if (!dir.isEmpty() && !loadCollected(dir, &error))
    QMessageBox::warning(this, tr("Load collected results"), error);
}

bool TuningPanel::exportCsv(const QString& path, QString* error) {
  auto st = core::writeTuneCsv(path.toStdString(), rows());
  if (!st.ok() && error)
    *error = QString::fromStdString(st.error().message());
  return st.ok();
}

bool TuningPanel::exportPng(const QString& path, QString* error) {
  if (m_maps.empty()) {
    if (error)
      *error = tr("nothing to export: run the grid first");
    return false;
  }
  std::vector<plot::HeatmapSpec> specs;
  for (const auto* map : m_maps)
    specs.push_back(map->spec());
  auto st = plot::renderHeatmaps(path.toStdString(), specs);
  if (!st.ok() && error)
    *error = QString::fromStdString(st.error().message());
  return st.ok();
}

void TuningPanel::chooseCsv() {
  const QString path = QFileDialog::getSaveFileName(this, tr("Export the tuning table"), "tune.csv",
                                                    tr("CSV (*.csv)"));
  QString error;
  if (!path.isEmpty() && !exportCsv(path, &error))
    QMessageBox::warning(this, tr("Export CSV"), error);
}

void TuningPanel::choosePng() {
  const QString path = QFileDialog::getSaveFileName(this, tr("Export the heat maps"), "heatmap.png",
                                                    tr("PNG image (*.png)"));
  QString error;
  if (!path.isEmpty() && !exportPng(path, &error))
    QMessageBox::warning(this, tr("Export PNG"), error);
}

}  // namespace peduncle::ui
