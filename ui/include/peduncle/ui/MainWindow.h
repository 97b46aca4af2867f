#pragma once

#include <QMainWindow>
#include <QMap>
#include <QStringList>
#include <map>
#include <memory>
#include <vector>

#include "peduncle/core/cloud/LabelSchema.h"
#include "peduncle/core/detector/DetectorConfig.h"
#include "peduncle/core/io/CloudIO.h"
#include "peduncle/ui/CloudLoadJob.h"

class QAction;
class QActionGroup;
class QLabel;
class QMenu;
class QSpinBox;
class QTimer;

namespace peduncle::core {
struct Dataset;
struct ScoredCloud;
}  // namespace peduncle::core

namespace peduncle::ui {

class AssistController;
class AssistPanel;
class CloudListPanel;
class CloudView;
class CutPoseController;
class CutPosePanel;
class DetectorController;
class LabelDocument;
class LabelPanel;
class LiveController;
class LoadProgress;
class RegionGrowController;
class ReviewPanel;
class TrainPanel;
class TuningPanel;
enum class ColourMode;
enum class Tool;

/// Peduncle Studio's main window: the 3D view of the open cloud, the clouds of the session or
/// dataset with their annotation progress, and the labelling tools (brush, lasso, region grow,
/// eraser, fill) with undo, saving into the file or a sidecar, and crash recovery.
/// The window builds the menus, docks and status bar and wires the view, the document, the
/// panels and the controllers (loading, region grow, detector, live mode, tuning), whose work
/// runs on workers; the window never waits for them.
class MainWindow : public QMainWindow {
  Q_OBJECT
 public:
  explicit MainWindow(QWidget* parent = nullptr);
  ~MainWindow() override;

  /// Adds the clouds to the session list and opens the first.
  void openFiles(const QStringList& paths);
  /// Opens one cloud (in the background). The current cloud stays until the new one loaded.
  /// Unsaved labels are asked about (Save, Discard, Cancel: keep the open cloud) once the new
  /// cloud has loaded, so a file that cannot be read leaves them as they are, unasked.
  bool openFile(const QString& path);
  /// Lists a dataset manifest's clouds (with trip and colour) and opens its first cloud.
  bool openDataset(const QString& manifestPath);
  /// Looks for recovery files of unsaved labels from an earlier session and offers to restore
  /// them (a non-modal dialog named "recoveryDialog"). Files that cannot be read are named in
  /// a warning ("unreadableRecoveryDialog") and kept, renamed to *.labels.unreadable.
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
  const std::vector<uint32_t>& regionPreview() const;
  RegionGrowController* regionGrow() const { return m_region; }
  LiveController* live() const { return m_live; }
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
  /// The classes in force for the open cloud: its dataset's `labels`, else a labels.json beside
  /// it, else the paper's; ids the cloud holds that the schema does not declare are added by
  /// number (LabelClass::declared false). The panels, keys, colours and counts follow it.
  const core::LabelSchema& schema() const { return *m_schema; }
  /// The target and ignored classes for training in the app (the dataset's `target`/`ignore`,
  /// else the schema's default target); a model's own roles count its review.
  const core::ClassRoles& roles() const { return m_roles; }
  /// The open dataset (null when none).
  const core::Dataset* dataset() const { return m_dataset.get(); }

  // Assisted annotation (MainWindowAssist.cpp).
  AssistController* assist() const { return m_assist; }

  // Cut poses and their ground truth (MainWindowCutPose.cpp).
  CutPoseController* cutPoses() const { return m_cutPoses; }
  CutPosePanel* cutPosePanel() const { return m_cutPanel; }
  /// Finds the open cloud's cuts with the panel's settings (its Find cuts button); a dialog
  /// says what is missing (a cloud, a detector, a fruit source). Returns whether it started.
  bool findCuts();
  /// Shows pepper `id`: selected in the list and the view, its points highlighted, the camera
  /// flown there.
  void selectPepper(int id);
  /// Writes the truth file beside the cloud (dialog on error).
  bool saveTruth();
  /// Ctrl+S: unsaved cut truth, and the labels.
  void saveAll();

 signals:
  /// The open cloud was scored by the current model (its scores are in the view and review).
  void cloudScored();
  void evaluationShown();
  void liveScored(const QString& message);
  void cloudLoaded(const QString& path);
  void loadFailed(const QString& path, const QString& message);
  void regionGrowReady();
  void regionPreviewChanged(int points);
  /// The cuts of the open cloud are on display.
  void cutsShown();

 protected:
  void dragEnterEvent(QDragEnterEvent* event) override;
  void dropEvent(QDropEvent* event) override;
  void closeEvent(QCloseEvent* event) override;

 private:
  void buildMenus();
  /// The Tools menu's paint-class actions (shortcuts = the schema's keys).
  void rebuildClassActions();
  /// Finds the schema of the cloud at `path` and, when it changed, shows it everywhere.
  void applySchema(const QString& path, const core::LabeledCloud& cloud);
  /// The roles the open cloud's review counts with: the model's, else the schema's.
  core::ClassRoles reviewRoles() const;
  void buildDocks();
  void buildStatusBar();
  void restoreSettings();
  void onLoaded(const QString& path, std::shared_ptr<core::LoadedCloud> cloud,
                const SidecarOutcome& sidecar);
  void onFailed(const QString& path, const QString& message);
  void onStroke(const std::vector<uint32_t>& indices);
  void onLabelsChanged(const std::vector<uint32_t>& indices);
  void onHover(int64_t index);
  void setTool(Tool tool);
  void setColourMode(ColourMode mode);
  void setPaintClass(uint32_t id);
  void escape();
  void applyPendingRecovery();
  /// Save / Discard / Cancel for unsaved labels, then for unsaved cut truth; false = cancel.
  bool maybeSave();
  bool maybeSaveLabels();
  bool maybeSaveTruth();
  bool hasUnsavedWork() const;
  void saveAs();
  void showError(const QString& title, const QString& message);
  void addRecent(const QString& path);
  void rebuildRecentMenu();
  void addToSession(const QString& path);
  void updateStatus();
  void updateTitle();
  void updateEditActions();
  void buildRegionGrow();
  /// Grows again from the seed (parameters or labels changed).
  void regrow();
  void cancelRegion();
  void showRegionPreview(const std::vector<uint32_t>& previous);
  void buildDetectorDocks();
  void buildLiveMode();
  void onTrained(const QString& summary);
  void onScored(std::shared_ptr<const core::ScoredCloud> scored);
  void showScores(const std::vector<float>& scores);
  void scoreOpenCloud();
  void startLive();
  /// The train panel's configuration with the open cloud's classes (target, negatives,
  /// ignored, names): what training and live mode fit.
  core::DetectorConfig configWithClasses() const;
  void exportScored();
  void exportPrCsv();
  void exportChartPng();
  void buildAssist();
  void buildCutPoseDock();
  void onCutsFound();
  void onCutPointPicked(uint32_t index);
  void onTruthCutDragged(int truthId, uint32_t index);
  void cutPlaced(const QString& how);  ///< status and list after a placement or a move
  void showTruth();
  void loadPepperModel();

  // The open cloud and the controllers working on it.
  CloudView* m_view = nullptr;
  LabelDocument* m_doc = nullptr;
  std::shared_ptr<core::Dataset> m_dataset;
  CloudLoadJob* m_loader = nullptr;
  RegionGrowController* m_region = nullptr;
  DetectorController* m_detector = nullptr;
  LiveController* m_live = nullptr;
  CutPoseController* m_cutPoses = nullptr;
  AssistController* m_assist = nullptr;
  AssistPanel* m_assistPanel = nullptr;
  int64_t m_hovered = -1;  ///< the point under the pointer (one-click assist)
  std::shared_ptr<const core::LabelSchema> m_schema = core::LabelSchema::paperShared();
  core::ClassRoles m_roles;
  QMap<QString, QString> m_pendingRecovery;  ///< cloud path -> recovery file to apply on open

  // Panels, actions, status bar.
  CloudListPanel* m_cloudList = nullptr;
  LabelPanel* m_labelPanel = nullptr;
  TrainPanel* m_trainPanel = nullptr;
  ReviewPanel* m_reviewPanel = nullptr;
  TuningPanel* m_tuningPanel = nullptr;
  CutPosePanel* m_cutPanel = nullptr;
  QMenu* m_recentMenu = nullptr;
  QMenu* m_toolsMenu = nullptr;
  QAction* m_classesEnd = nullptr;  ///< the class actions are inserted before it
  std::vector<QAction*> m_classActions;
  std::map<ColourMode, QAction*> m_colourActions;
  std::map<Tool, QAction*> m_toolActions;
  QAction* m_undo = nullptr;
  QAction* m_redo = nullptr;
  QActionGroup* m_documentActions = nullptr;  ///< save, save as
  QSpinBox* m_pointSize = nullptr;
  QLabel* m_statusLabel = nullptr;
  QString m_unitsWarning;  ///< core::checkUnits' warning for the open cloud, or empty
  QString m_unitsShort;    ///< the same in a few words, for the status bar
  QLabel* m_hoverLabel = nullptr;
  LoadProgress* m_loadProgress = nullptr;

  // Autosave: every few seconds and every few strokes.
  QTimer* m_autosaveTimer = nullptr;
  int m_autosaveStrokes = 10;
};

}  // namespace peduncle::ui
