#pragma once

// Internal to peduncle_ui: the status bar's progress of a cloud being loaded, with Cancel.

#include <QProgressBar>
#include <QPushButton>
#include <QWidget>

namespace peduncle::ui {

class LoadProgress : public QWidget {
  Q_OBJECT
 public:
  explicit LoadProgress(QWidget* parent = nullptr);

  /// Shows the bar at 0 and the Cancel button.
  void begin();
  void setProgress(double fraction, const QString& message);
  /// Hides both.
  void end();

 signals:
  void cancelRequested();

 private:
  QProgressBar* m_bar = nullptr;
};

}  // namespace peduncle::ui
