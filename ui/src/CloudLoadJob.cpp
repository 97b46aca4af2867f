#include "peduncle/ui/CloudLoadJob.h"

#include <QFileInfo>

#include "JobRunner.h"
#include "peduncle/core/io/LabelSidecar.h"

namespace peduncle::ui {

core::Result<core::LoadedCloud> readCloudAndSidecar(const QString& path, core::Progress* progress,
                                                    SidecarOutcome* sidecar) {
  // Every id the file holds is shown: the classes of the cloud's schema by name, the others by
  // number (MainWindow::schema), never refused or merged.
  core::ReadOptions options;
  options.validateLabels = false;
  auto outcome = core::readCloud(path.toStdString(), options, progress);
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

CloudLoadJob::CloudLoadJob(QObject* parent) : QObject(parent), m_runner(new JobRunner(this)) {
  qRegisterMetaType<std::shared_ptr<peduncle::core::LoadedCloud>>();
  qRegisterMetaType<peduncle::ui::SidecarOutcome>();
  connect(m_runner, &JobRunner::progress, this, &CloudLoadJob::progress);
}

CloudLoadJob::~CloudLoadJob() {
  m_runner->shutdown();
}

bool CloudLoadJob::isRunning() const {
  return m_runner->isRunning();
}

QString CloudLoadJob::path() const {
  return isRunning() ? m_path : QString();
}

void CloudLoadJob::cancel() {
  m_runner->abandon();
}

void CloudLoadJob::wait() {
  m_runner->wait();
}

void CloudLoadJob::start(const QString& path) {
  struct Outcome {
    core::Result<core::LoadedCloud> cloud = core::Error{};
    SidecarOutcome sidecar;
  };
  m_path = path;
  m_runner->start(
      [path](JobRunner::Context& job) {
        Outcome out;
        out.cloud = readCloudAndSidecar(path, job.progress(), &out.sidecar);
        return out;
      },
      [this, path](Outcome out) {
        if (out.cloud.ok())
          emit loaded(path, std::make_shared<core::LoadedCloud>(std::move(out.cloud).value()),
                      out.sidecar);
        else if (!out.cloud.error().isCancelled())
          emit failed(path, QString::fromStdString(out.cloud.error().message()));
      });
}

}  // namespace peduncle::ui
