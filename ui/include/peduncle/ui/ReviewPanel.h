#pragma once

#include <QWidget>
#include <memory>
#include <vector>

#include "peduncle/core/detector/Detector.h"
#include "peduncle/core/eval/Review.h"

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QListWidget;
class QRadioButton;
class QSlider;
class QTimer;
class QSpinBox;

namespace peduncle::ui {

class PrChartView;

/// The review panel: precision-recall curves of the current model on an evaluation set
/// (overall and per colour, trip or cloud), the operating point at a threshold (slider, or a
/// click on the curve) with the exact counts, true/false positive/negative colours for the open
/// cloud, and a browser of false-positive (or false-negative) clusters.
///
/// The counts and curves come from core (confusionAt on the evaluation's labelled points, core
/// clusterOutcomes on the open cloud's points); the panel only shows them and emits what the
/// window should do in the 3D view.
class ReviewPanel : public QWidget {
  Q_OBJECT
 public:
  enum class EvaluationSet { OpenCloud, DatasetTest, DatasetTrain, DatasetAll };
  explicit ReviewPanel(QWidget* parent = nullptr);

  EvaluationSet evaluationSet() const;
  void setEvaluationSet(EvaluationSet set);
  /// none, colour, trip or cloud.
  QString groupBy() const;
  void setDatasetAvailable(bool available);

  /// Shows an evaluation (curves, counts) and puts the threshold at its best-F1 point.
  void setEvaluation(std::shared_ptr<const core::ModelEvaluation> evaluation);
  const core::ModelEvaluation* evaluation() const { return m_eval.get(); }
  /// The classes (relabel choices) and the roles outcomes are counted with: the model's target
  /// is positive, its negatives negative, the rest (ignored, ids outside) unlabelled.
  void setClasses(std::shared_ptr<const core::LabelSchema> schema, const core::ClassRoles& roles);
  const core::ClassRoles& roles() const { return m_roles; }
  /// The relabel choice (class id) and the ids offered.
  uint32_t relabelClass() const;
  std::vector<uint32_t> relabelChoices() const;
  /// The open cloud and the model's scores of its points (NaN where not scored).
  void setOpenCloud(std::shared_ptr<const core::LabeledCloud> cloud, std::vector<float> scores);
  void clearOpenCloud();
  /// The scores given with setOpenCloud (empty when none).
  const std::vector<float>& openScores() const { return m_scores; }
  /// The open cloud's labels changed: outcomes and clusters follow, after a short pause (a
  /// burst of strokes recomputes them once).
  void labelsChanged();

  double threshold() const { return m_threshold; }
  void setThreshold(double threshold);
  /// Counts at the threshold over the evaluation's labelled points (core confusionAt).
  core::Confusion counts() const;
  /// Per point of the open cloud at the threshold (unlabelled or unscored: Unlabelled).
  const std::vector<core::Outcome>& outcomes() const { return m_outcomes; }
  /// The clusters listed in the browser, in the listed order.
  const std::vector<core::OutcomeCluster>& clusters() const { return m_clusters; }
  core::Outcome browsedOutcome() const;
  void setBrowsedOutcome(core::Outcome which);
  core::ClusterParams clusterParams() const;
  int selectedCluster() const;
  void selectCluster(int row);
  void stepCluster(int step);
  PrChartView* chart() const { return m_chart; }
  QString countsText() const;

 signals:
  void evaluateRequested();
  /// Outcomes per point changed (threshold or labels): the window recolours the view.
  void outcomesChanged(const std::vector<uint8_t>& codes);
  void outcomeShownChanged(uint8_t code, bool shown);
  void showOutcomesRequested();
  /// A cluster was selected: fly there and highlight it.
  void clusterChosen(const peduncle::core::OutcomeCluster& cluster);
  /// Relabel the selected cluster with `label` (one undoable step).
  void relabelRequested(const std::vector<uint32_t>& indices, uint32_t label);
  void exportScoredRequested();
  void exportCsvRequested();
  void exportPngRequested();

 private:
  /// The slider spans the finite scores' range (unchanged when there is none).
  void fitSliderTo(const std::vector<float>& scores);
  void updateSlider();
  void updateOutcomes();
  void updateClusters();
  void updateCounts();

  /// The relabel default: a false positive is usually the target, a false negative not.
  void chooseRelabelDefault();

  std::shared_ptr<const core::LabelSchema> m_schema = core::LabelSchema::paperShared();
  core::ClassRoles m_roles;
  std::shared_ptr<const core::ModelEvaluation> m_eval;
  std::shared_ptr<const core::LabeledCloud> m_cloud;
  std::vector<float> m_scores;
  std::vector<core::Outcome> m_outcomes;
  std::vector<core::OutcomeCluster> m_clusters;
  double m_threshold = 0;
  double m_sliderLow = -2, m_sliderHigh = 2;
  bool m_settingSlider = false;
  QTimer* m_labelsTimer = nullptr;

  QComboBox* m_set = nullptr;
  QComboBox* m_group = nullptr;
  PrChartView* m_chart = nullptr;
  QSlider* m_slider = nullptr;
  QDoubleSpinBox* m_thresholdSpin = nullptr;
  QLabel* m_counts = nullptr;
  QRadioButton* m_browseFp = nullptr;
  QRadioButton* m_browseFn = nullptr;
  QComboBox* m_order = nullptr;
  QDoubleSpinBox* m_tolerance = nullptr;
  QSpinBox* m_minPoints = nullptr;
  QListWidget* m_list = nullptr;
  QComboBox* m_relabel = nullptr;
};

}  // namespace peduncle::ui
