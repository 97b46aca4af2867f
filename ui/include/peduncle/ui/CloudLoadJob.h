#pragma once

#include <QObject>
#include <QString>
#include <memory>

#include "peduncle/core/base/Progress.h"
#include "peduncle/core/io/CloudIO.h"

namespace peduncle::ui {

class JobRunner;

/// What happened to a sidecar next to a loaded cloud.
struct SidecarOutcome {
  enum Kind { None, Applied, Refused } kind = None;
  QString path;
  QString message;  ///< for Refused: why (names the file)
};

/// Reads `path` and, when a label sidecar lies next to it, takes the labels from the sidecar
/// if it matches the cloud (point count and positions checksum), else keeps the file's labels
/// and reports the refusal. Runs on any thread.
core::Result<core::LoadedCloud> readCloudAndSidecar(const QString& path, core::Progress* progress,
                                                    SidecarOutcome* sidecar);

/// Loads a cloud on a worker thread (through a JobRunner). Progress and the result come back as
/// signals on the GUI thread; the worker never touches a widget. Only the newest load reports.
class CloudLoadJob : public QObject {
  Q_OBJECT
 public:
  explicit CloudLoadJob(QObject* parent = nullptr);
  ~CloudLoadJob() override;

  /// Starts loading; a load already running is cancelled first (and reports nothing).
  void start(const QString& path);
  /// Cancels the running load; it reports nothing.
  void cancel();
  /// True from start() until loaded() or failed() (false once cancelled).
  bool isRunning() const;
  /// The cloud being loaded (empty when none).
  QString path() const;
  /// Blocks until the current job (if any) has finished; for shutdown and tests.
  void wait();

 signals:
  void progress(double fraction, const QString& message);
  void loaded(const QString& path, std::shared_ptr<peduncle::core::LoadedCloud> cloud,
              const peduncle::ui::SidecarOutcome& sidecar);
  void failed(const QString& path, const QString& message);

 private:
  JobRunner* m_runner = nullptr;
  QString m_path;
};

}  // namespace peduncle::ui

Q_DECLARE_METATYPE(std::shared_ptr<peduncle::core::LoadedCloud>)
Q_DECLARE_METATYPE(peduncle::ui::SidecarOutcome)
