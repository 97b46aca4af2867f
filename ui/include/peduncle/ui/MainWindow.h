#pragma once

#include <QMainWindow>
#include <QMap>
#include <QStringList>
#include <memory>
#include <set>
#include <vector>

#include "peduncle/core/io/CloudIO.h"
#include "peduncle/ui/CloudLoadJob.h"

class QAction;
class QActionGroup;
class QLabel;
class QMenu;
class QProgressBar;
class QPushButton;
class QSpinBox;
class QTimer;

namespace peduncle::core {
class RegionGrower;
class LiveTrainer;
struct Dataset;
struct ScoredCloud;
}  // namespace peduncle::core

namespace peduncle::ui {

class CloudListPanel;
class CloudView;
class DetectorController;
class LabelDocument;
class LabelPanel;
class ReviewPanel;
class TrainPanel;
class TuningPanel;
enum class Tool;

/// Peduncle Studio's main window: the 3D view of the open cloud, the clouds of the session or
/// dataset with their annotation progress, and the labelling tools (brush, lasso, region grow,
/// eraser, fill) with undo, saving into the file or a sidecar, and crash recovery.
/// Loading and region-grow preparation run on workers; the window never waits for them.
class MainWindow : public QMainWindow {
  Q_OBJECT
 public:
  explicit MainWindow(QWidget* parent = nullptr);
  ~MainWindow() override;

  /// Adds the clouds to the session list and opens the first.
  void openFiles(const QStringList& paths);
  /// Opens one cloud (in the background). The current cloud stays until the new one loaded.
  /// Asks to save unsaved labels first; returns false when the user cancelled.
  bool openFile(const QString& path);
  /// Lists a dataset manifest's clouds (with trip and colour) and opens its first cloud.
  bool openDataset(const QString& manifestPath);
  /// Looks for recovery files of unsaved labels from an earlier session and offers to restore
  /// them (a non-modal dialog named "recoveryDialog").
  void checkRecovery();

  CloudView* view() const { return m_view; }
  LabelDocument* document() const { return m_doc; }
  CloudListPanel* cloudList() const { return m_cloudList; }
  LabelPanel* labelPanel() const { return m_labelPanel; }
  /// The cloud on display (null before the first successful load).
  std::shared_ptr<const core::LoadedCloud> current() const;
  QString currentPath() const;
  bool isLoading() const;
  QStringList recentFiles() const;
  /// Writes the recovery file now (what the autosave timer does).
  bool autosaveNow();
  /// Saves the labels (Ctrl+S); errors go to a dialog. Returns whether it saved.
  bool saveLabels();
  /// Saves (if needed) and opens the next (+1) or previous (-1) cloud of the list.
  bool stepCloud(int step);
  bool isRegionGrowReady() const;
  /// The region-grow preview on display (empty when none).
  const std::vector<uint32_t>& regionPreview() const { return m_regionPreview; }
  void applyRegion();

  // Train, tune and review (MainWindowDetector.cpp).
  DetectorController* detector() const { return m_detector; }
  TrainPanel* trainPanel() const { return m_trainPanel; }
  ReviewPanel* reviewPanel() const { return m_reviewPanel; }
  TuningPanel* tuningPanel() const { return m_tuningPanel; }
  /// Loads a model file (dialog on error) and scores the open cloud with it.
  bool openModel(const QString& path);
  /// Trains with the train panel's settings and source (same as its Train button).
  void startTraining();
  /// Evaluates the model on the review panel's evaluation set (same as its Evaluate button).
  void startEvaluation();
  /// Exports (the review panel's buttons ask for a path, then call these); false + dialog on error.
  bool exportScoredCloud(const QString& path);
  bool exportPrCsv(const QString& path);
  bool exportChartPng(const QString& path);
  /// The open dataset (null when none).
  const core::Dataset* dataset() const { return m_dataset.get(); }

 signals:
  /// The open cloud was scored by the current model (its scores are in the view and review).
  void cloudScored();
  void evaluationShown();
  void liveScored(const QString& message);
  void cloudLoaded(const QString& path);
  void loadFailed(const QString& path, const QString& message);
  void regionGrowReady();
  void regionPreviewChanged(int points);

 protected:
  void dragEnterEvent(QDragEnterEvent* event) override;
  void dropEvent(QDropEvent* event) override;
  void closeEvent(QCloseEvent* event) override;

 private:
  void buildMenus();
  void buildDocks();
  void buildStatusBar();
  void restoreSettings();
  void onLoaded(const QString& path, std::shared_ptr<core::LoadedCloud> cloud,
                const SidecarOutcome& sidecar);
  void onFailed(const QString& path, const QString& message);
  void onProgress(double fraction, const QString& message);
  void onStroke(const std::vector<uint32_t>& indices);
  void onLabelsChanged(const std::vector<uint32_t>& indices);
  void onHover(int64_t index);
  void setTool(Tool tool);
  void setPaintClass(uint32_t id);
  void escape();
  void applyPendingRecovery();
  /// Save / Discard / Cancel for unsaved labels; false = cancel.
  bool maybeSave();
  void saveAs();
  void showError(const QString& title, const QString& message);
  void addRecent(const QString& path);
  void rebuildRecentMenu();
  void addToSession(const QString& path);
  void updateStatus();
  void updateTitle();
  void updateEditActions();
  void prepareRegionGrow();
  void growFrom(uint32_t seed);
  void regrow();
  void cancelRegion();
  void buildDetectorDocks();
  void onTrained(const QString& summary);
  void onScored(std::shared_ptr<const core::ScoredCloud> scored);
  void scoreOpenCloud();
  void requestLiveRetrain();
  void runLiveRetrain();
  void prepareLive();
  void exportScored();
  void exportPrCsv();
  void exportChartPng();

  CloudView* m_view = nullptr;
  CloudLoadJob* m_loader = nullptr;
  LabelDocument* m_doc = nullptr;
  QString m_loadingPath;
  QMap<QString, QString> m_pendingRecovery;  ///< cloud path -> recovery file to apply on open

  std::shared_ptr<core::RegionGrower> m_grower;
  bool m_growerBuilding = false;
  int64_t m_regionSeed = -1;
  uint64_t m_growGeneration = 0;   ///< newest region grow (older results are dropped)
  uint64_t m_cloudGeneration = 0;  ///< which cloud a region grower was built for
  std::vector<uint32_t> m_regionPreview;

  QMenu* m_recentMenu = nullptr;
  QActionGroup* m_colourGroup = nullptr;
  QAction* m_colourRgb = nullptr;
  QAction* m_colourOverlay = nullptr;
  QAction* m_colourLabels = nullptr;
  QAction* m_colourScore = nullptr;
  QActionGroup* m_toolGroup = nullptr;
  QAction* m_toolNavigate = nullptr;
  QAction* m_toolBrush = nullptr;
  QAction* m_toolLasso = nullptr;
  QAction* m_toolGrow = nullptr;
  QAction* m_undo = nullptr;
  QAction* m_redo = nullptr;
  QAction* m_save = nullptr;
  QAction* m_saveAs = nullptr;
  QAction* m_edl = nullptr;
  QSpinBox* m_pointSize = nullptr;
  CloudListPanel* m_cloudList = nullptr;
  LabelPanel* m_labelPanel = nullptr;
  QLabel* m_statusLabel = nullptr;
  QLabel* m_hoverLabel = nullptr;
  QProgressBar* m_progressBar = nullptr;
  QPushButton* m_cancelButton = nullptr;
  QTimer* m_autosaveTimer = nullptr;
  QTimer* m_countsTimer = nullptr;
  QTimer* m_reviewTimer = nullptr;
  int m_autosaveStrokes = 10;

  DetectorController* m_detector = nullptr;
  TrainPanel* m_trainPanel = nullptr;
  ReviewPanel* m_reviewPanel = nullptr;
  TuningPanel* m_tuningPanel = nullptr;
  QAction* m_colourOutcome = nullptr;
  std::shared_ptr<core::Dataset> m_dataset;
  std::shared_ptr<const core::ScoredCloud> m_scored;
  std::vector<float> m_openScores;  ///< newest scores of the open cloud's points (model or live)
  bool m_liveShowScores = false;
  std::vector<uint32_t> m_highlight;
  // Live mode: features of the open cloud once, then retrain + re-score after strokes.
  std::shared_ptr<core::LiveTrainer> m_live;
  uint64_t m_liveGeneration = 0;
  bool m_liveBuilding = false;
  bool m_liveRunning = false;
  bool m_livePending = false;
  QTimer* m_liveTimer = nullptr;
};

}  // namespace peduncle::ui
