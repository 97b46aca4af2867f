#pragma once

#include <QFutureWatcher>
#include <QString>
#include <QWidget>
#include <map>
#include <memory>

class QTreeWidget;
class QTreeWidgetItem;

namespace peduncle::ui {

/// The clouds of the session or of an open dataset, with field trip, colour and annotation
/// progress (share of points labelled and the count per class). Counts of clouds not open are
/// read in the background (labels from the file, or from a matching sidecar).
class CloudListPanel : public QWidget {
  Q_OBJECT
 public:
  struct Entry {
    QString path;
    QString id;      ///< shown name (the manifest id, else the file name)
    int trip = -1;   ///< field trip, -1 when unknown
    QString colour;  ///< red / green / mixed, empty when unknown
  };
  explicit CloudListPanel(QWidget* parent = nullptr);
  ~CloudListPanel() override;

  /// Adds entries not yet listed (by path) and counts their labels in the background.
  void addEntries(const std::vector<Entry>& entries);
  void clear();
  bool contains(const QString& path) const;
  int count() const;
  QString pathAt(int row) const;
  int rowOf(const QString& path) const;
  /// Marks the open cloud (bold).
  void setCurrent(const QString& path);
  /// The cloud after (step 1) or before (step -1) `path`, or empty at the end.
  QString neighbour(const QString& path, int step) const;
  /// Updates a row's annotation progress: points per label id.
  void setCounts(const QString& path, const std::map<uint32_t, std::size_t>& counts);
  /// The open cloud, whose counts come from the window (with unsaved labels), not the file.
  void setLiveCloud(const QString& path);
  /// The shown progress text of a row ("62.5 %"), for tests.
  QString progressText(const QString& path) const;
  /// Blocks until the background counting is done (tests).
  void waitForCounts();
  QTreeWidget* tree() const { return m_tree; }

 signals:
  void activated(const QString& path);

 private:
  void countNext();
  QTreeWidgetItem* itemOf(const QString& path) const;

  QTreeWidget* m_tree = nullptr;
  std::vector<QString> m_toCount;
  bool m_counting = false;  ///< one reader at a time; only its callback clears this
  uint64_t m_generation = 0;
  QString m_live;
  QFutureWatcher<void>* m_watcher = nullptr;
  std::shared_ptr<bool> m_alive;
};

}  // namespace peduncle::ui
