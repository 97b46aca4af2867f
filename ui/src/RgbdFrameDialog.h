#pragma once

#include <QDialog>
#include <QString>

class QDialogButtonBox;
class QDoubleSpinBox;
class QLabel;
class QLineEdit;
class QProgressBar;

namespace peduncle::ui {

class JobRunner;

/// File > Open RGB-D frame: picks a colour PNG, a 16-bit depth PNG registered to it, pinhole
/// intrinsics (JSON) and an optional label mask, the depth scale and where the organized PCD
/// goes. Accepting converts the frame with core (readRgbdFrame, writeRgbdFramePcd) on a worker,
/// with a progress bar; Cancel during the conversion stops it (nothing is written once it was
/// asked to stop) and keeps the dialog open. A bad input keeps the dialog open with a message
/// naming the file and the reason.
class RgbdFrameDialog : public QDialog {
  Q_OBJECT
 public:
  explicit RgbdFrameDialog(QWidget* parent = nullptr);

  void setColourPath(const QString& path);
  void setDepthPath(const QString& path);
  void setIntrinsicsPath(const QString& path);
  void setLabelsPath(const QString& path);
  void setDepthScale(double scale);
  void setOutputPath(const QString& path);
  /// The PCD written by the last successful convert().
  QString outputPath() const;

  /// Converts the chosen files here and now; false with `error` set (file: reason) on bad
  /// input.
  bool convert(QString* error);
  /// True while the worker converts (after accept()).
  bool isConverting() const;

 public slots:
  /// Starts the conversion on a worker; the dialog closes (accepted) when it succeeded.
  void accept() override;
  /// While converting: stops the conversion and stays open. Otherwise closes.
  void reject() override;

 signals:
  /// The conversion started by accept() ended: ok, or the error (empty when cancelled).
  void converted(bool ok, const QString& error);

 private:
  void setConverting(bool on);

  JobRunner* m_runner;
  QProgressBar* m_progress;
  QLabel* m_state;
  QDialogButtonBox* m_buttons;
  QLineEdit* m_colour;
  QLineEdit* m_depth;
  QLineEdit* m_intrinsics;
  QLineEdit* m_labels;
  QLineEdit* m_output;
  QDoubleSpinBox* m_scale;
};

}  // namespace peduncle::ui
