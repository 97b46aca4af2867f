#pragma once

#include <QMainWindow>
#include <QStringList>
#include <memory>

#include "peduncle/core/CloudIO.h"

class QAction;
class QActionGroup;
class QLabel;
class QListWidget;
class QMenu;
class QProgressBar;
class QPushButton;
class QSpinBox;

namespace peduncle::ui {

class CloudLoadJob;
class CloudView;

/// Peduncle Studio's main window: a 3D view of the open cloud, a list of the clouds of this
/// session, File > Open / Open Recent / drag and drop, colour by RGB or label, point size, and
/// `R` back to the sensor view. Loading runs on a worker with progress and Cancel.
class MainWindow : public QMainWindow {
  Q_OBJECT
 public:
  explicit MainWindow(QWidget* parent = nullptr);
  ~MainWindow() override;

  /// Adds the clouds to the session list and opens the first.
  void openFiles(const QStringList& paths);
  /// Opens one cloud (in the background). The current cloud stays until the new one loaded.
  void openFile(const QString& path);

  CloudView* view() const { return m_view; }
  /// The cloud on display (null before the first successful load).
  std::shared_ptr<const core::LoadedCloud> current() const { return m_current; }
  QString currentPath() const { return m_currentPath; }
  bool isLoading() const;
  QStringList recentFiles() const;

 signals:
  void cloudLoaded(const QString& path);
  void loadFailed(const QString& path, const QString& message);

 protected:
  void dragEnterEvent(QDragEnterEvent* event) override;
  void dropEvent(QDropEvent* event) override;
  void closeEvent(QCloseEvent* event) override;

 private:
  void buildMenus();
  void buildDocks();
  void onLoaded(const QString& path, std::shared_ptr<core::LoadedCloud> cloud);
  void onFailed(const QString& path, const QString& message);
  void onProgress(double fraction, const QString& message);
  void addRecent(const QString& path);
  void rebuildRecentMenu();
  void addToSession(const QString& path);
  void updateStatus();

  CloudView* m_view = nullptr;
  CloudLoadJob* m_loader = nullptr;
  std::shared_ptr<const core::LoadedCloud> m_current;
  QString m_currentPath;
  QString m_loadingPath;

  QMenu* m_recentMenu = nullptr;
  QActionGroup* m_colourGroup = nullptr;
  QAction* m_colourRgb = nullptr;
  QAction* m_colourLabels = nullptr;
  QSpinBox* m_pointSize = nullptr;
  QListWidget* m_sessionList = nullptr;
  QLabel* m_statusLabel = nullptr;
  QProgressBar* m_progressBar = nullptr;
  QPushButton* m_cancelButton = nullptr;
};

}  // namespace peduncle::ui
