#pragma once

#include <QString>
#include <QWidget>
#include <memory>
#include <vector>

#include "peduncle/core/detector/NamedConfig.h"
#include "peduncle/core/eval/SweepPlan.h"
#include "peduncle/core/eval/Tune.h"
#include "peduncle/core/io/Dataset.h"
#include "peduncle/ui/TuneHeatMap.h"

class QCheckBox;
class QComboBox;
class QLabel;
class QProgressBar;
class QPushButton;
class QSpinBox;
class QVBoxLayout;

namespace peduncle::ui {

class TuningController;

/// Grid search over the open dataset (kernels x gamma x C, folds grouped by cloud), through
/// core::runTune as `peduncle tune` does, on a worker thread (run by its TuningController; the
/// panel is the controller's view and its settings form). A heat map per kernel fills in
/// cell by cell as fits finish; clicking a finished cell asks for that setting
/// (settingChosen). Cancel keeps the finished cells. Features are cached across runs in
/// cacheDirectory(), so a second run over the same clouds skips the feature computation.
class TuningPanel : public QWidget {
  Q_OBJECT
 public:
  explicit TuningPanel(QWidget* parent = nullptr);
  ~TuningPanel() override;  ///< cancels a run and waits for it

  /// The dataset to tune on (manifest path; splits listed from it). Empty disables Run.
  void setDataset(const QString& manifestPath);
  QString dataset() const { return m_manifestPath; }
  /// Preprocessing + features (and standardise, balance, seed, max samples) to tune with;
  /// set by the train panel. The grid replaces its kernel settings.
  void setDetectorConfig(const core::DetectorConfig& config);
  const core::DetectorConfig& detectorConfig() const { return m_config; }

  /// The split whose training clouds are tuned on; false when the dataset has no such split.
  bool setSplit(const QString& name);
  QString split() const;
  /// Kernels to sweep (default linear, rbf, poly, as `peduncle tune`).
  void setKernels(const std::vector<core::Kernel>& kernels);
  std::vector<core::Kernel> kernels() const;
  enum class GridPreset { Paper, Libsvm, Custom };
  /// paper: 16 settings per kernel; libsvm: grid.py's log2 ranges (core::paperGrid/libsvmGrid).
  void setGridPreset(GridPreset preset);
  GridPreset gridPreset() const;
  /// An explicit grid, as `peduncle tune --gammas --Cs` (core::customGrid); selects Custom.
  void setGrid(const std::vector<double>& gammas, const std::vector<double>& Cs);
  void setFolds(int folds);
  int folds() const;
  /// Validate on the split's test clouds instead of folds (`peduncle tune --validate`).
  void setValidateOnTest(bool on);
  bool validateOnTest() const;
  /// Cap on fitting points per fit (stratified); 0 = all.
  void setMaxSamples(std::size_t points);
  std::size_t maxSamples() const;
  /// Grid cells fitted in parallel (0 = all cores).
  void setThreads(int threads) { m_threads = threads; }

  /// The feature cache (default: QStandardPaths::CacheLocation + "/tune").
  QString cacheDirectory() const { return m_cacheDir; }
  void setCacheDirectory(const QString& folder) { m_cacheDir = folder; }

  /// What Run would pass to core::runTune (outDir and cacheDir left for the run to fill), or
  /// an error meant for a person.
  core::Result<core::TuneOptions> tuneOptions() const;

  void start();   ///< same as pressing Run (nothing happens while a run is going)
  void cancel();  ///< keeps the finished cells
  bool isRunning() const;
  /// Finished fits so far, one core::TuneRow per cell and fold, in grid order.
  const std::vector<core::TuneRow>& rows() const;
  /// The grid of the current (or last) run and its folds.
  const std::vector<core::TuneCell>& cells() const;
  int runFolds() const;
  /// Mean validation AUC per cell of cells() (NaN until all its folds are in).
  std::vector<double> cellMeans() const;
  /// The best finished cell; false when none has finished.
  bool bestCell(core::TuneCell* cell, double* meanAuc) const;
  QString statusText() const;

  /// tune.csv's format (core::writeTuneCsv), written atomically.
  bool exportCsv(const QString& path, QString* error);
  /// The heat maps side by side as on screen (renderHeatmaps, like heatmap.png of `peduncle
  /// tune`), written atomically.
  bool exportPng(const QString& path, QString* error);
  /// The grid as a plan for a cluster (core::writeTunePlan: DIR/plan.json and DIR/tune.sbatch,
  /// one array task per cell), the settings tuneOptions() gives; the plan's feature cache is
  /// DIR/cache. `peduncle tune --collect DIR`, or loadCollected(), brings the results back.
  bool exportPlan(const QString& planDir, QString* error);
  /// The cells computed so far from a plan folder into the heat maps (missing cells stay
  /// empty, and the status names them), and the plan's settings into the form: kernels, grid,
  /// folds (or validation on the test clouds), points per fit and, when the open dataset has
  /// it, the split. False with `error` when it holds no readable plan.
  bool loadCollected(const QString& planDir, QString* error);
  TuneHeatMap* heatMap(core::Kernel kernel) const;  ///< nullptr if that kernel was not run
  TuningController* controller() const { return m_controller; }

 signals:
  /// A finished cell was clicked: the main window trains that setting and applies it (gamma
  /// is 0 for linear, where it plays no part).
  void settingChosen(peduncle::core::Kernel kernel, double gamma, double C);
  /// A fit (one cell and fold) finished; `count` = rows().size().
  void rowFinished(int count);
  /// All folds of a cell are in: the cell is coloured.
  void cellFinished(peduncle::core::Kernel kernel, double gamma, double C, double meanAuc);
  /// The run ended: completed, cancelled (finished cells kept) or failed (after failed()).
  void finished(bool cancelled);
  void failed(const QString& message);

 private:
  void rowAdded(const core::TuneRow& row, int cell);
  void runEnded(bool cancelled, const QString& error);
  void refreshHeatMaps();
  void rebuildHeatMaps();
  void updateControls();
  void updateStatus(const QString& lead);
  /// The form shows `plan`'s settings (after loadCollected); a note for the status when the
  /// plan's dataset is not the open one.
  QString showPlanSettings(const core::TunePlan& plan);
  void chooseCsv();
  void choosePng();
  void choosePlanFolder();
  void chooseCollected();

  QString m_manifestPath;
  std::unique_ptr<core::Dataset> m_dataset;
  core::DetectorConfig m_config;
  std::vector<double> m_customGammas, m_customCs;
  int m_threads = 0;
  QString m_cacheDir;

  TuningController* m_controller = nullptr;
  std::vector<TuneHeatMap*> m_maps;

  QLabel* m_datasetLabel = nullptr;
  QComboBox* m_split = nullptr;
  QCheckBox* m_validate = nullptr;
  std::vector<std::pair<core::Kernel, QCheckBox*>> m_kernelBoxes;
  QComboBox* m_grid = nullptr;
  QSpinBox* m_folds = nullptr;
  QSpinBox* m_maxSamples = nullptr;
  QSpinBox* m_screen = nullptr;  ///< TuneOptions::screenSamples (0: off)
  QPushButton* m_run = nullptr;
  QPushButton* m_cancel = nullptr;
  QProgressBar* m_progress = nullptr;
  QLabel* m_status = nullptr;
  QVBoxLayout* m_mapsLayout = nullptr;
  QPushButton* m_exportCsv = nullptr;
  QPushButton* m_exportPng = nullptr;
  QPushButton* m_exportPlan = nullptr;
  QPushButton* m_loadCollected = nullptr;
};

}  // namespace peduncle::ui
