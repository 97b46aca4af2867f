#pragma once

#include <QString>
#include <QWidget>
#include <map>
#include <memory>
#include <vector>

#include "peduncle/core/cloud/LabelSchema.h"
#include "peduncle/core/cloud/LabeledCloud.h"

class QTimer;
class QTreeWidget;
class QTreeWidgetItem;

namespace peduncle::ui {

class JobRunner;

/// The clouds of the session or of an open dataset, with field trip, colour and annotation
/// progress (share of points labelled and the count per class of the schema in force, ids it
/// does not declare in an "Other ids" column by number). Counts of clouds not open are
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
  /// The classes of the count columns (the paper's until set); the rows are refilled.
  void setSchema(std::shared_ptr<const core::LabelSchema> schema);
  /// A row's text in the column of class `id` (or the "Other ids" column for an id the schema
  /// does not declare), for tests.
  QString countText(const QString& path, uint32_t id) const;
  /// Updates a row's annotation progress: points per label id.
  void setCounts(const QString& path, const std::map<uint32_t, std::size_t>& counts);
  /// The open cloud, whose counts come from `cloud` in memory (with unsaved labels), not from
  /// the file; shown now.
  void setLiveCloud(const QString& path, std::shared_ptr<const core::LabeledCloud> cloud);
  /// The open cloud's labels changed: its counts follow, after a short pause (a burst of
  /// strokes recounts once).
  void liveLabelsChanged();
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
  void showCounts(QTreeWidgetItem* item, const std::map<uint32_t, std::size_t>& counts);
  int otherColumn() const;

  QTreeWidget* m_tree = nullptr;
  std::shared_ptr<const core::LabelSchema> m_schema;
  std::map<QString, std::map<uint32_t, std::size_t>> m_countsOf;  ///< by absolute path
  std::vector<QString> m_toCount;
  QString m_live;
  std::shared_ptr<const core::LabeledCloud> m_liveCloud;
  QTimer* m_liveCounts = nullptr;
  JobRunner* m_reader = nullptr;  ///< one cloud read at a time
};

}  // namespace peduncle::ui
