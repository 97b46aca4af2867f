#include "peduncle/ui/CloudListPanel.h"

#include <QCoreApplication>
#include <QFileInfo>
#include <QHeaderView>
#include <QTimer>
#include <QTreeWidget>
#include <QVBoxLayout>

#include "JobRunner.h"
#include "peduncle/core/cloud/LabelSchema.h"
#include "peduncle/ui/CloudLoadJob.h"

namespace peduncle::ui {

namespace {
enum Column { kName, kTrip, kColour, kProgress, kFirstClass };
}

CloudListPanel::CloudListPanel(QWidget* parent)
    : QWidget(parent), m_liveCounts(new QTimer(this)), m_reader(new JobRunner(this)) {
  m_liveCounts->setSingleShot(true);
  m_liveCounts->setInterval(500);  // at most twice a second while painting
  connect(m_liveCounts, &QTimer::timeout, this, [this] {
    if (m_liveCloud)
      setCounts(m_live, m_liveCloud->labelCounts());
  });
  m_tree = new QTreeWidget(this);
  m_tree->setObjectName("cloudList");
  m_tree->setRootIsDecorated(false);
  m_tree->setUniformRowHeights(true);
  m_tree->setSortingEnabled(false);
  setSchema(core::LabelSchema::paperShared());
  m_tree->header()->setSectionResizeMode(QHeaderView::ResizeToContents);
  setMinimumWidth(160);
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(0, 0, 0, 0);
  layout->addWidget(m_tree);
  connect(m_tree, &QTreeWidget::itemActivated, this, [this](QTreeWidgetItem* item, int) {
    emit activated(item->data(kName, Qt::UserRole).toString());
  });
}

CloudListPanel::~CloudListPanel() {
  m_toCount.clear();
  m_reader->shutdown();
}

void CloudListPanel::clear() {
  // A read in flight is cancelled; its result is dropped.
  m_toCount.clear();
  m_reader->abandon();
  m_tree->clear();
  m_countsOf.clear();
}

void CloudListPanel::setSchema(std::shared_ptr<const core::LabelSchema> schema) {
  m_schema = std::move(schema);
  QStringList headers{"Cloud", "Trip", "Colour", "Done"};
  for (const auto& c : m_schema->classes())
    if (c.id != core::kUnlabelled && c.declared)
      headers << QString::fromStdString(c.display);
  headers << "Other ids";
  m_tree->setColumnCount(headers.size());
  m_tree->setHeaderLabels(headers);
  for (int i = 0; i < m_tree->topLevelItemCount(); ++i) {
    QTreeWidgetItem* item = m_tree->topLevelItem(i);
    for (int c = kFirstClass; c < m_tree->columnCount(); ++c)
      item->setText(c, QString());
    const auto it = m_countsOf.find(item->data(kName, Qt::UserRole).toString());
    if (it != m_countsOf.end())
      showCounts(item, it->second);
  }
}

int CloudListPanel::otherColumn() const {
  return m_tree->columnCount() - 1;
}

QString CloudListPanel::countText(const QString& path, uint32_t id) const {
  QTreeWidgetItem* item = itemOf(path);
  if (!item)
    return QString();
  int column = kFirstClass;
  for (const auto& c : m_schema->classes()) {
    if (c.id == core::kUnlabelled || !c.declared)
      continue;
    if (c.id == id)
      return item->text(column);
    ++column;
  }
  return item->text(otherColumn());
}

void CloudListPanel::setLiveCloud(const QString& path,
                                  std::shared_ptr<const core::LabeledCloud> cloud) {
  m_live = QFileInfo(path).absoluteFilePath();
  m_liveCloud = std::move(cloud);
  m_liveCounts->stop();
  if (m_liveCloud)
    setCounts(m_live, m_liveCloud->labelCounts());
}

void CloudListPanel::liveLabelsChanged() {
  if (m_liveCloud)
    m_liveCounts->start();
}

QTreeWidgetItem* CloudListPanel::itemOf(const QString& given) const {
  const QString path = QFileInfo(given).absoluteFilePath();
  for (int i = 0; i < m_tree->topLevelItemCount(); ++i) {
    QTreeWidgetItem* item = m_tree->topLevelItem(i);
    if (item->data(kName, Qt::UserRole).toString() == path)
      return item;
  }
  return nullptr;
}

bool CloudListPanel::contains(const QString& path) const {
  return itemOf(path) != nullptr;
}

int CloudListPanel::count() const {
  return m_tree->topLevelItemCount();
}

QString CloudListPanel::pathAt(int row) const {
  QTreeWidgetItem* item = m_tree->topLevelItem(row);
  return item ? item->data(kName, Qt::UserRole).toString() : QString();
}

int CloudListPanel::rowOf(const QString& path) const {
  QTreeWidgetItem* item = itemOf(path);
  return item ? m_tree->indexOfTopLevelItem(item) : -1;
}

void CloudListPanel::addEntries(const std::vector<Entry>& entries) {
  for (Entry e : entries) {
    e.path = QFileInfo(e.path).absoluteFilePath();
    if (contains(e.path))
      continue;
    auto* item = new QTreeWidgetItem(m_tree);
    item->setText(kName, e.id.isEmpty() ? QFileInfo(e.path).fileName() : e.id);
    item->setData(kName, Qt::UserRole, e.path);
    item->setToolTip(kName, e.path);
    if (e.trip >= 0)
      item->setText(kTrip, QString::number(e.trip));
    item->setText(kColour, e.colour);
    item->setText(kProgress, "...");
    m_toCount.push_back(e.path);
  }
  countNext();
}

void CloudListPanel::countNext() {
  if (m_toCount.empty() || m_reader->isRunning())
    return;
  const QString path = m_toCount.front();
  m_toCount.erase(m_toCount.begin());
  struct Counted {
    bool ok = false;
    std::map<uint32_t, std::size_t> counts;
  };
  // One cloud at a time on a worker; the counts come back to the GUI thread.
  m_reader->start(
      [path](JobRunner::Context& job) {
        Counted out;
        auto loaded = readCloudAndSidecar(path, job.progress(), nullptr);
        out.ok = loaded.ok();
        if (out.ok)
          out.counts = loaded.value().cloud.labelCounts();
        return out;
      },
      [this, path](Counted counted) {
        // The open cloud's counts come from the window (unsaved labels included).
        if (path != m_live) {
          if (counted.ok)
            setCounts(path, counted.counts);
          else if (QTreeWidgetItem* item = itemOf(path))
            item->setText(kProgress, "unreadable");
        }
        countNext();
      });
}

void CloudListPanel::waitForCounts() {
  while (!m_toCount.empty() || m_reader->isRunning()) {
    m_reader->wait();
    QCoreApplication::sendPostedEvents(m_reader);  // the result, delivered to the runner
  }
}

void CloudListPanel::setCounts(const QString& path, const std::map<uint32_t, std::size_t>& counts) {
  QTreeWidgetItem* item = itemOf(path);
  if (!item)
    return;
  std::size_t total = 0, labelled = 0;
  for (const auto& [id, n] : counts) {
    total += n;
    if (id != core::kUnlabelled)
      labelled += n;
  }
  m_countsOf[item->data(kName, Qt::UserRole).toString()] = counts;
  item->setText(
      kProgress,
      total ? QString::number(100.0 * double(labelled) / double(total), 'f', 1) + " %" : "empty");
  showCounts(item, counts);
}

void CloudListPanel::showCounts(QTreeWidgetItem* item,
                                const std::map<uint32_t, std::size_t>& counts) {
  int column = kFirstClass;
  for (const auto& c : m_schema->classes()) {
    if (c.id == core::kUnlabelled || !c.declared)
      continue;
    auto it = counts.find(c.id);
    item->setText(column++, QString::number(it == counts.end() ? 0 : it->second));
  }
  // Ids the schema does not declare: each by its number, never added to a declared class.
  QStringList other;
  for (const auto& [id, n] : counts) {
    const core::LabelClass* c = m_schema->find(id);
    if (id != core::kUnlabelled && (!c || !c->declared))
      other << QString("%1: %2").arg(id).arg(n);
  }
  item->setText(otherColumn(), other.join(", "));
  item->setToolTip(otherColumn(), other.isEmpty() ? QString()
                                                  : "Label ids the schema does not declare "
                                                    "(id: points)");
}

QString CloudListPanel::progressText(const QString& path) const {
  QTreeWidgetItem* item = itemOf(path);
  return item ? item->text(kProgress) : QString();
}

void CloudListPanel::setCurrent(const QString& path) {
  for (int i = 0; i < m_tree->topLevelItemCount(); ++i) {
    QTreeWidgetItem* item = m_tree->topLevelItem(i);
    const bool current =
        item->data(kName, Qt::UserRole).toString() == QFileInfo(path).absoluteFilePath();
    for (int c = 0; c < m_tree->columnCount(); ++c) {
      QFont f = item->font(c);
      f.setBold(current);
      item->setFont(c, f);
    }
    if (current)
      m_tree->setCurrentItem(item);
  }
}

QString CloudListPanel::neighbour(const QString& path, int step) const {
  const int row = rowOf(path);
  if (row < 0)
    return QString();
  return pathAt(row + step);
}

}  // namespace peduncle::ui
