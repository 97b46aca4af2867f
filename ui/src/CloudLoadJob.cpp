#include "peduncle/ui/CloudLoadJob.h"

#include <QFileInfo>
#include <QMetaObject>
#include <QPointer>
#include <QtConcurrent/QtConcurrent>

#include "Background.h"
#include "peduncle/core/io/LabelSidecar.h"

namespace peduncle::ui {

core::Result<core::LoadedCloud> readCloudAndSidecar(const QString& path, core::Progress* progress,
                                                    SidecarOutcome* sidecar) {
  auto outcome = core::readCloud(path.toStdString(), {}, progress);
  if (!outcome.ok())
    return outcome;
  const QString sidecarFile = QString::fromStdString(core::sidecarPath(path.toStdString()));
  if (!QFileInfo::exists(sidecarFile))
    return outcome;
  core::LoadedCloud loaded = std::move(outcome).value();
  SidecarOutcome result;
  result.path = sidecarFile;
  auto labels = core::readSidecarFor(sidecarFile.toStdString(), loaded.cloud);
  if (labels.ok()) {
    loaded.cloud.labels() = std::move(labels).value();
    loaded.info.labelField = "sidecar";
    result.kind = SidecarOutcome::Applied;
    result.message = "Labels from " + QFileInfo(sidecarFile).fileName();
  } else {
    result.kind = SidecarOutcome::Refused;
    result.message = QString::fromStdString(labels.error().message());
  }
  if (sidecar)
    *sidecar = result;
  return loaded;
}

struct CloudLoadJob::Running {
  QString path;
  std::shared_ptr<core::Progress> progress;
  QFuture<void> future;
};

CloudLoadJob::CloudLoadJob(QObject* parent) : QObject(parent) {
  qRegisterMetaType<std::shared_ptr<peduncle::core::LoadedCloud>>();
  qRegisterMetaType<peduncle::ui::SidecarOutcome>();
}

CloudLoadJob::~CloudLoadJob() {
  cancel();
  wait();
}

bool CloudLoadJob::isRunning() const {
  return m_running && m_running->future.isRunning();
}

void CloudLoadJob::cancel() {
  if (m_running)
    m_running->progress->cancel();
}

void CloudLoadJob::wait() {
  if (m_running)
    m_running->future.waitForFinished();
}

void CloudLoadJob::start(const QString& path) {
  cancel();
  auto running = std::make_shared<Running>();
  running->path = path;
  QPointer<CloudLoadJob> self(this);
  std::weak_ptr<Running> weak = running;
  running->progress = detail::postingProgress(
      this, [this](double f, const QString& message) { emit progress(f, message); });
  auto progress = running->progress;
  m_running = running;
  running->future = QtConcurrent::run([self, weak, path, progress] {
    auto sidecar = std::make_shared<SidecarOutcome>();
    auto outcome =
        std::make_shared<Outcome>(readCloudAndSidecar(path, progress.get(), sidecar.get()));
    if (!self)
      return;
    QMetaObject::invokeMethod(
        self.data(),
        [self, weak, path, outcome, sidecar] {
          auto current = weak.lock();
          // A superseded or cancelled job reports nothing.
          if (!self || !current || self->m_running != current)
            return;
          if (current->progress->cancelled())
            return;
          if (outcome->ok()) {
            emit self->loaded(
                path, std::make_shared<core::LoadedCloud>(std::move(*outcome).value()), *sidecar);
          } else {
            emit self->failed(path, QString::fromStdString(outcome->error().message()));
          }
        },
        Qt::QueuedConnection);
  });
}

}  // namespace peduncle::ui
