#include "peduncle/ui/LabelDocument.h"

#include <algorithm>

#include <QCryptographicHash>
#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QStandardPaths>

#include "JobRunner.h"
#include "peduncle/core/cloud/LabelSchema.h"
#include "peduncle/core/io/LabelSidecar.h"
#include "peduncle/core/io/LabelsInPlace.h"

namespace peduncle::ui {

namespace {

/// A sidecar next to a file whose labels were just written into it would override them on the
/// next open: move it aside (kept, not deleted).
void supersedeSidecar(const QString& cloudPath) {
  const QString sidecar = QString::fromStdString(core::sidecarPath(cloudPath.toStdString()));
  if (!QFile::exists(sidecar))
    return;
  QFile::remove(sidecar + ".superseded");
  QFile::rename(sidecar, sidecar + ".superseded");
}

}  // namespace

LabelDocument::LabelDocument(const QString& path, std::shared_ptr<core::LoadedCloud> cloud,
                             QObject* parent)
    : QObject(parent),
      m_path(path),
      m_cloud(std::move(cloud)),
      m_recoveryRunner(std::make_unique<JobRunner>()) {}

LabelDocument::~LabelDocument() {
  m_recoveryRunner->shutdown();  // a recovery write on its way ends whole (it is atomic)
}

void LabelDocument::notify(const std::vector<uint32_t>& indices) {
  emit labelsChanged(indices);
  const bool dirty = isDirty();
  if (dirty != m_lastDirty) {
    m_lastDirty = dirty;
    emit dirtyChanged(dirty);
  }
}

void LabelDocument::pushStep() {
  m_undoIds.push_back(m_nextId++);
  m_redoIds.clear();
  ++m_sinceRecovery;
  // The history drops its oldest steps past its memory budget: mirror that.
  while (m_undoIds.size() > m_history.undoSteps()) {
    if (m_savedId == 0 || m_undoIds.front() == m_savedId)
      m_savedLost = true;  // the saved state can no longer be reached by undo
    m_undoIds.erase(m_undoIds.begin());
  }
}

std::size_t LabelDocument::apply(const std::vector<uint32_t>& indices, uint32_t label,
                                 const std::set<uint32_t>& locked) {
  auto& labels = m_cloud->cloud.labels();
  std::vector<uint32_t> changed;
  changed.reserve(indices.size());
  for (uint32_t i : indices)
    if (i < labels.size() && labels[i] != label && !locked.count(labels[i]))
      changed.push_back(i);
  std::vector<uint32_t> before;
  before.reserve(changed.size());
  for (uint32_t i : changed)
    before.push_back(labels[i]);
  const std::size_t n = m_history.apply(labels, changed, label);
  recount(changed, before);
  if (n) {
    pushStep();
    notify(changed);
  }
  return n;
}

std::size_t LabelDocument::applyEach(const std::vector<uint32_t>& indices,
                                     const std::vector<uint32_t>& labels) {
  auto& now = m_cloud->cloud.labels();
  std::vector<uint32_t> before;
  before.reserve(indices.size());
  for (uint32_t i : indices)
    before.push_back(i < now.size() ? now[i] : 0);
  const std::size_t n = m_history.applyEach(now, indices, labels);
  recount(indices, before);
  if (n) {
    pushStep();
    notify(indices);
  }
  return n;
}

std::size_t LabelDocument::fillUnlabelled(uint32_t label) {
  const auto& labels = m_cloud->cloud.labels();
  std::vector<uint32_t> indices;
  for (std::size_t i = 0; i < labels.size(); ++i)
    if (labels[i] == core::kUnlabelled)
      indices.push_back(static_cast<uint32_t>(i));
  return apply(indices, label);
}

const std::map<uint32_t, std::size_t>& LabelDocument::labelCounts() const {
  if (!m_countsValid) {
    m_counts = m_cloud->cloud.labelCounts();
    m_countsValid = true;
  }
  return m_counts;
}

void LabelDocument::recount(const std::vector<uint32_t>& indices,
                            const std::vector<uint32_t>& before) {
  if (!m_countsValid)
    return;
  // A point listed twice would be counted out twice: count again when asked.
  if (!std::is_sorted(indices.begin(), indices.end()) ||
      std::adjacent_find(indices.begin(), indices.end()) != indices.end()) {
    m_countsValid = false;
    return;
  }
  const auto& labels = m_cloud->cloud.labels();
  // Runs of points that went from one label to the same other are counted as one change of
  // the map (a stroke of a million points is a few runs).
  uint32_t from = 0, to = 0;
  std::size_t run = 0;
  const auto flush = [&] {
    if (run == 0)
      return;
    auto old = m_counts.find(from);
    if (old != m_counts.end()) {
      old->second -= std::min(old->second, run);
      if (old->second == 0)
        m_counts.erase(old);
    }
    m_counts[to] += run;
    run = 0;
  };
  for (std::size_t k = 0; k < indices.size(); ++k) {
    const uint32_t i = indices[k];
    if (i >= labels.size() || labels[i] == before[k])
      continue;
    if (run && (before[k] != from || labels[i] != to))
      flush();
    from = before[k];
    to = labels[i];
    ++run;
  }
  flush();
}

bool LabelDocument::undo() {
  m_countsValid = false;  // counted again when asked
  auto touched = m_history.undo(m_cloud->cloud.labels());
  if (touched.empty() && m_undoIds.empty())
    return false;
  if (!m_undoIds.empty()) {
    m_redoIds.push_back(m_undoIds.back());
    m_undoIds.pop_back();
  }
  ++m_sinceRecovery;
  notify(touched);
  return true;
}

bool LabelDocument::redo() {
  m_countsValid = false;
  auto touched = m_history.redo(m_cloud->cloud.labels());
  if (touched.empty() && m_redoIds.empty())
    return false;
  if (!m_redoIds.empty()) {
    m_undoIds.push_back(m_redoIds.back());
    m_redoIds.pop_back();
  }
  ++m_sinceRecovery;
  notify(touched);
  return true;
}

bool LabelDocument::isDirty() const {
  if (m_savedLost)
    return true;
  const uint64_t top = m_undoIds.empty() ? 0 : m_undoIds.back();
  return top != m_savedId;
}

void LabelDocument::discardChanges() {
  markSaved();
  removeRecovery();
}

void LabelDocument::markSaved() {
  m_savedId = m_undoIds.empty() ? 0 : m_undoIds.back();
  m_savedLost = false;
  m_sinceRecovery = 0;
  if (m_lastDirty) {
    m_lastDirty = false;
    emit dirtyChanged(false);
  }
}

LabelDocument::SaveTarget LabelDocument::saveTarget() const {
  const core::CloudFileInfo& info = m_cloud->info;
  SaveTarget t;
  if (info.format != core::CloudFormat::Ply && info.format != core::CloudFormat::Pcd &&
      info.format != core::CloudFormat::Text) {
    t.path = QString::fromStdString(core::sidecarPath(m_path.toStdString()));
    t.sidecar = true;
    t.reason = "this format has no label field";
    return t;
  }
  // PLY, PCD and text: the labels go into the file's own label field or class column, nothing
  // else changes (core::writeLabelsInPlace); save() falls back to the sidecar when the file
  // cannot hold them (a text cloud without a class column, say).
  t.path = m_path;
  return t;
}

bool LabelDocument::save(QString* message, QString* error) {
  const SaveTarget target = saveTarget();
  const std::string out = target.path.toStdString();
  core::Status status;
  SaveTarget used = target;
  if (!target.sidecar) {
    // Told the scale the cloud was read with: its coordinates are the file's times that.
    status = core::writeLabelsInPlace(out, m_cloud->cloud, m_cloud->info.scale);
    if (!status.ok() && (status.error().kind == core::ErrorKind::Unsupported ||
                         status.error().kind == core::ErrorKind::Invalid)) {
      // The file cannot take the labels without losing something, or changed on disk: the
      // sidecar keeps them and the file stays as it is.
      used.path = QString::fromStdString(core::sidecarPath(m_path.toStdString()));
      used.sidecar = true;
      used.reason = QString::fromStdString(status.error().reason);
    }
  }
  if (used.sidecar) {
    if (m_rejectedSidecar && QFile::exists(used.path)) {
      // Keep the refused sidecar for inspection instead of overwriting it.
      const QString aside = used.path + ".rejected";
      QFile::remove(aside);
      QFile::rename(used.path, aside);
    }
    status = core::writeSidecar(used.path.toStdString(), m_cloud->cloud,
                                QFileInfo(m_path).absoluteFilePath().toStdString());
  }
  if (!status.ok()) {
    if (error)
      *error = QString::fromStdString(status.error().message());
    return false;
  }
  if (used.sidecar)
    m_rejectedSidecar = false;
  else
    supersedeSidecar(used.path);
  if (message)
    *message = used.sidecar ? QString("Labels saved to %1, not into the cloud file: %2")
                                  .arg(QFileInfo(used.path).fileName(), used.reason)
                            : QString("Labels saved into %1").arg(QFileInfo(used.path).fileName());
  markSaved();
  removeRecovery();
  emit saved(used.path);
  return true;
}

bool LabelDocument::saveAs(const QString& path, QString* message, QString* error) {
  core::WriteOptions options;
  options.writeScores = m_cloud->cloud.hasScores();
  const core::Status status = core::writeCloud(path.toStdString(), m_cloud->cloud, options);
  if (!status.ok()) {
    if (error)
      *error = QString::fromStdString(status.error().message());
    return false;
  }
  supersedeSidecar(path);
  removeRecovery();
  // The new file holds exactly what our writer wrote: later saves can rewrite it in place.
  core::CloudFileInfo& info = m_cloud->info;
  info.format = core::formatFromExtension(path.toStdString());
  info.encoding = info.format == core::CloudFormat::Ply ? "binary_little_endian" : "binary";
  info.fields = {"x", "y", "z", "red", "green", "blue", "label"};
  if (options.writeScores)
    info.fields.push_back("score");
  info.hasScores = options.writeScores;
  info.dropped = 0;
  info.height = 1;
  info.width = m_cloud->cloud.size();
  info.labelField = "label";
  m_path = path;
  m_rejectedSidecar = false;
  if (message)
    *message = QString("Saved %1").arg(QFileInfo(path).fileName());
  markSaved();
  emit saved(path);
  return true;
}

QString LabelDocument::recoveryFolder() {
  return QStandardPaths::writableLocation(QStandardPaths::AppDataLocation) + "/recovery";
}

QString LabelDocument::recoveryPathFor(const QString& cloudPath) {
  const QByteArray key = QFileInfo(cloudPath).absoluteFilePath().toUtf8();
  const QString hash =
      QString::fromLatin1(QCryptographicHash::hash(key, QCryptographicHash::Sha1).toHex().left(16));
  return recoveryFolder() + "/" + QFileInfo(cloudPath).fileName() + "." + hash + ".labels";
}

bool LabelDocument::writeRecovery(QString* error) {
  if (!isDirty()) {
    removeRecovery();
    return true;
  }
  QDir().mkpath(recoveryFolder());
  const std::string path = recoveryPathFor(m_path).toStdString();
  const std::string source = QFileInfo(m_path).absoluteFilePath().toStdString();
  if (m_cloud->cloud.size() > m_asyncRecoveryAbove) {
    // One write at a time, so that an older snapshot never lands after a newer one.
    m_recoveryRunner->wait();
    core::SidecarContents contents;
    contents.points = m_cloud->cloud.size();
    contents.source = source;
    contents.labels = m_cloud->cloud.labels();
    // The positions never change: their checksum is taken once, on the worker (0.25 s at 20M).
    std::shared_ptr<const core::LoadedCloud> cloud = m_cloud;
    const std::optional<uint64_t> known = m_checksum;
    struct Written {
      core::Status status;
      uint64_t checksum = 0;
    };
    m_recoveryRunner->start(
        [path, cloud, known, contents = std::move(contents)](JobRunner::Context&) mutable {
          contents.checksum = known ? *known : core::positionsChecksum(cloud->cloud);
          return Written{core::writeSidecar(path, contents), contents.checksum};
        },
        [this](const Written& written) {
          m_checksum = written.checksum;
          if (!written.status.ok())
            emit recoveryFailed(QString::fromStdString(written.status.error().message()));
        });
    m_sinceRecovery = 0;
    return true;
  }
  const core::Status status = core::writeSidecar(path, m_cloud->cloud, source);
  if (!status.ok()) {
    if (error)
      *error = QString::fromStdString(status.error().message());
    return false;
  }
  m_sinceRecovery = 0;
  return true;
}

void LabelDocument::removeRecovery() const {
  waitForRecovery();  // else a write on its way would bring the file back
  QFile::remove(recoveryPathFor(m_path));
}

void LabelDocument::waitForRecovery() const {
  m_recoveryRunner->wait();
}

}  // namespace peduncle::ui
