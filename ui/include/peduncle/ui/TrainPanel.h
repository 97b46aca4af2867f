#pragma once

#include <QWidget>

#include "peduncle/core/detector/NamedConfig.h"

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QProgressBar;
class QPushButton;
class QSpinBox;

namespace peduncle::ui {

/// The train panel: the detector configuration (preset, features, radii, preprocessing,
/// kernel, gamma, C, class balance, training cap), what to train on, Train / Cancel with
/// progress, the result, model save / load, and the live-mode switch. Widgets and signals only.
class TrainPanel : public QWidget {
  Q_OBJECT
 public:
  enum class Source { OpenCloud, SessionClouds, DatasetSplit };
  explicit TrainPanel(QWidget* parent = nullptr);

  core::DetectorConfig config() const;
  void setConfig(const core::DetectorConfig& config);
  /// Loads a named configuration ("paper", "best") into the widgets.
  void setPreset(const QString& name);
  /// Only the SVM parameters (a tuning cell).
  void setSvm(core::Kernel kernel, double gamma, double C);
  Source source() const;
  void setSource(Source source);
  /// The dataset's split names (empty: no dataset, the split source is disabled).
  void setSplits(const QStringList& splits);
  QString split() const;
  void setSplit(const QString& name);

  void setRunning(bool running);
  void setProgress(double fraction, const QString& message);
  void setResult(const QString& text);
  QString resultText() const;
  void setModelInfo(const QString& text);
  bool liveMode() const;
  void setLiveMode(bool on);

 signals:
  void trainRequested();
  void cancelRequested();
  void saveModelRequested();
  void loadModelRequested();
  void liveModeToggled(bool on);
  void configEdited();

 private:
  void markCustom();
  QComboBox* m_preset = nullptr;
  QComboBox* m_colour = nullptr;
  QComboBox* m_geometry = nullptr;
  QCheckBox* m_context = nullptr;
  QDoubleSpinBox* m_rn = nullptr;
  QDoubleSpinBox* m_ri = nullptr;
  QCheckBox* m_sor = nullptr;
  QSpinBox* m_sorK = nullptr;
  QDoubleSpinBox* m_sorStd = nullptr;
  QDoubleSpinBox* m_voxel = nullptr;
  QComboBox* m_kernel = nullptr;
  QDoubleSpinBox* m_gamma = nullptr;
  QDoubleSpinBox* m_C = nullptr;
  QCheckBox* m_balance = nullptr;
  QCheckBox* m_standardise = nullptr;
  QSpinBox* m_maxSamples = nullptr;
  QComboBox* m_source = nullptr;
  QComboBox* m_split = nullptr;
  QPushButton* m_train = nullptr;
  QPushButton* m_cancel = nullptr;
  QProgressBar* m_progress = nullptr;
  QLabel* m_result = nullptr;
  QLabel* m_modelInfo = nullptr;
  QCheckBox* m_live = nullptr;
  bool m_loading = false;
};

}  // namespace peduncle::ui
