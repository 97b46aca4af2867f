#pragma once

#include <QObject>
#include <QString>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <vector>

#include "peduncle/core/cloud/LabelHistory.h"
#include "peduncle/core/io/CloudIO.h"

namespace peduncle::ui {

class JobRunner;

/// The labels being edited on one open cloud: strokes with undo/redo, the unsaved-changes
/// state, saving (into the cloud file when its format holds labels and nothing would be lost,
/// else into a sidecar next to it) and the crash-recovery file.
///
/// Lives on the GUI thread. Every write is atomic (core writers).
class LabelDocument : public QObject {
  Q_OBJECT
 public:
  LabelDocument(const QString& path, std::shared_ptr<core::LoadedCloud> cloud,
                QObject* parent = nullptr);
  ~LabelDocument() override;

  const QString& path() const { return m_path; }
  core::LoadedCloud& loaded() { return *m_cloud; }
  std::shared_ptr<core::LoadedCloud> shared() const { return m_cloud; }
  const core::LabeledCloud& cloud() const { return m_cloud->cloud; }
  /// The cloud itself, shared (kept alive by the loaded file it belongs to).
  std::shared_ptr<const core::LabeledCloud> sharedCloud() const {
    return std::shared_ptr<const core::LabeledCloud>(m_cloud, &m_cloud->cloud);
  }

  /// Labels `indices` with `label`, leaving points of locked classes; one undo step.
  std::size_t apply(const std::vector<uint32_t>& indices, uint32_t label,
                    const std::set<uint32_t>& locked = {});
  /// Each index gets its own label (restore, relabel a cluster); one undo step.
  std::size_t applyEach(const std::vector<uint32_t>& indices, const std::vector<uint32_t>& labels);
  /// Every unlabelled point gets `label`.
  std::size_t fillUnlabelled(uint32_t label);
  bool undo();
  bool redo();
  /// Points per label id, as LabeledCloud::labelCounts(), kept up to date by strokes without a
  /// pass over the cloud (a stroke on 20M points must not count them all).
  const std::map<uint32_t, std::size_t>& labelCounts() const;
  bool canUndo() const { return m_history.canUndo(); }
  bool canRedo() const { return m_history.canRedo(); }
  const core::LabelHistory& history() const { return m_history; }

  /// The user chose to throw the unsaved labels away: the document counts as clean and its
  /// recovery file goes.
  void discardChanges();
  /// Whether the labels differ from what was last saved (undoing back to it makes it clean).
  bool isDirty() const;
  /// Steps applied since the recovery file was last written.
  int strokesSinceRecovery() const { return m_sinceRecovery; }

  /// Where Ctrl+S writes: the cloud file itself, or its sidecar (and why).
  struct SaveTarget {
    QString path;
    bool sidecar = false;
    QString reason;  ///< why a sidecar, for the status bar
  };
  SaveTarget saveTarget() const;
  /// Saves to saveTarget(); on success the document is clean and the recovery file removed.
  /// Returns a message for the status bar, or throws nothing: errors come back in `error`.
  bool save(QString* message, QString* error);
  /// Writes the whole cloud (points, colours, labels, scores) to `path` (format from its
  /// extension) and makes it the document's file.
  bool saveAs(const QString& path, QString* message, QString* error);

  /// The sidecar next to this cloud was refused when the cloud was opened (kept on disk until
  /// a save replaces it, then renamed to .rejected rather than overwritten).
  void setRejectedSidecar(bool rejected) { m_rejectedSidecar = rejected; }

  /// The crash-recovery file for a cloud path (in the application's data folder).
  static QString recoveryPathFor(const QString& cloudPath);
  static QString recoveryFolder();
  /// Writes the recovery file when there are unsaved labels; returns false with `error` set
  /// when writing failed. A cloud of more than asyncRecoveryAbove() points is written on a
  /// worker from a snapshot of its labels (0.7 s on the GUI thread at 20M points, every few
  /// strokes): true then means started, and a failure comes later as recoveryFailed().
  bool writeRecovery(QString* error);
  /// Removes the recovery file, after any write of it still running.
  void removeRecovery() const;
  /// Tests: blocks until a recovery write on its way has ended.
  void waitForRecovery() const;
  static constexpr std::size_t kAsyncRecoveryAbove = 2'000'000;
  std::size_t asyncRecoveryAbove() const { return m_asyncRecoveryAbove; }
  void setAsyncRecoveryAbove(std::size_t points) { m_asyncRecoveryAbove = points; }

 signals:
  /// Labels of `indices` changed (stroke, undo, redo).
  void labelsChanged(const std::vector<uint32_t>& indices);
  void dirtyChanged(bool dirty);
  void saved(const QString& path);
  /// A recovery file written on a worker could not be written (the reason, naming the file).
  void recoveryFailed(const QString& error);

 private:
  void pushStep();
  void markSaved();
  void notify(const std::vector<uint32_t>& indices);
  /// `indices` move from `before` (their labels then) to their labels now.
  void recount(const std::vector<uint32_t>& indices, const std::vector<uint32_t>& before);
  mutable std::map<uint32_t, std::size_t> m_counts;
  mutable bool m_countsValid = false;

  QString m_path;
  std::shared_ptr<core::LoadedCloud> m_cloud;
  core::LabelHistory m_history;
  // Step ids mirror the history (undo stack and redo stack) so that "dirty" survives undo.
  std::vector<uint64_t> m_undoIds, m_redoIds;
  uint64_t m_nextId = 1;
  uint64_t m_savedId = 0;    ///< id on top of the undo stack at the last save (0 = none)
  bool m_savedLost = false;  ///< the saved state's step fell out of the bounded history
  bool m_lastDirty = false;
  bool m_rejectedSidecar = false;
  int m_sinceRecovery = 0;
  std::size_t m_asyncRecoveryAbove = kAsyncRecoveryAbove;
  mutable std::optional<uint64_t> m_checksum;  ///< of the positions, which never change
  std::unique_ptr<JobRunner> m_recoveryRunner;
};

}  // namespace peduncle::ui
