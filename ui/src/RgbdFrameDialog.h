#pragma once

#include <QDialog>
#include <QString>

class QDoubleSpinBox;
class QLineEdit;

namespace peduncle::ui {

/// File > Open RGB-D frame: picks a colour PNG, a 16-bit depth PNG registered to it, pinhole
/// intrinsics (JSON) and an optional label mask, the depth scale and where the organized PCD
/// goes. Accepting converts the frame with core (readRgbdFrame, writeRgbdFramePcd); a bad input
/// keeps the dialog open with a message naming the file and the reason.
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

  /// Converts the chosen files; false with `error` set (file: reason) on bad input.
  bool convert(QString* error);

 public slots:
  void accept() override;

 private:
  QLineEdit* m_colour;
  QLineEdit* m_depth;
  QLineEdit* m_intrinsics;
  QLineEdit* m_labels;
  QLineEdit* m_output;
  QDoubleSpinBox* m_scale;
};

}  // namespace peduncle::ui
