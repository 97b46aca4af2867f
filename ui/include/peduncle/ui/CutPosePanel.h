#pragma once

#include <QWidget>
#include <vector>

#include "peduncle/core/pose/CutEvaluation.h"
#include "peduncle/core/pose/CutPose.h"

class QDoubleSpinBox;
class QLabel;
class QProgressBar;
class QPushButton;
class QTableWidget;

namespace peduncle::ui {

/// The cut-pose panel: "Find cuts" with its settings (cut distance, threshold) and fruit source
/// (a pepper model, else the painted pepper labels), the list of peppers (status, confidence,
/// support, the reason as a tooltip, and against the truth when there is one: distance, axis
/// error, success), and the "annotate cut" tool's buttons. A view: the window acts on its
/// signals.
class CutPosePanel : public QWidget {
  Q_OBJECT
 public:
  explicit CutPosePanel(QWidget* parent = nullptr);

  /// Cut distance and threshold as set in the panel.
  core::CutPoseParams params() const;
  void setCutDistanceMm(double mm);
  void setThreshold(double threshold);

  void setRunning(bool running);
  void setProgress(double fraction, const QString& message);
  void setResult(const QString& text);
  QString resultText() const;
  void setFruitSource(const QString& text);

  /// Fills the list: one row per estimated pepper, and one per true pepper no estimate matched.
  void setPoses(const std::vector<core::PepperPose>& poses,
                const std::vector<core::PepperCutResult>& evaluation);
  int rowCount() const;
  /// Selects the row of pepper `id` without emitting pepperSelected (0 clears).
  void selectPepper(int id);
  int selectedPepper() const;

  void setAnnotating(bool on);
  bool isAnnotating() const;
  void setTruthState(const QString& text, bool canUndo, bool dirty);

 signals:
  void findRequested();
  void cancelRequested();
  void loadPepperModelRequested();
  void pepperSelected(int id);
  void annotateToggled(bool on);
  void undoPlacementRequested();
  void saveTruthRequested();

 private:
  QPushButton* m_find = nullptr;
  QPushButton* m_cancel = nullptr;
  QLabel* m_fruit = nullptr;
  QDoubleSpinBox* m_cutDistance = nullptr;
  QDoubleSpinBox* m_threshold = nullptr;
  QProgressBar* m_progress = nullptr;
  QLabel* m_result = nullptr;
  QTableWidget* m_list = nullptr;
  QPushButton* m_annotate = nullptr;
  QPushButton* m_undo = nullptr;
  QPushButton* m_save = nullptr;
  QLabel* m_truth = nullptr;
};

}  // namespace peduncle::ui
