#pragma once

#include <QWidget>

class QCheckBox;
class QLabel;
class QProgressBar;
class QPushButton;

namespace peduncle::ui {

/// The Assist dock: proposals on or off, accept all / reject, the last proposal's figures,
/// progress with cancel, and the one-click keys. Only widgets and signals (AssistController
/// does the work; MainWindow wires them).
class AssistPanel : public QWidget {
  Q_OBJECT
 public:
  explicit AssistPanel(QWidget* parent = nullptr);
  void setProposing(bool on);
  bool isProposing() const;
  void setSummary(const QString& text);
  void setBusy(bool busy);
  void setProgress(double fraction, const QString& message);

 signals:
  void proposingChanged(bool on);
  void acceptAllRequested();
  void rejectRequested();
  void cancelRequested();

 private:
  QCheckBox* m_propose = nullptr;
  QPushButton* m_accept = nullptr;
  QPushButton* m_reject = nullptr;
  QPushButton* m_cancel = nullptr;
  QLabel* m_summary = nullptr;
  QProgressBar* m_progress = nullptr;
};

}  // namespace peduncle::ui
