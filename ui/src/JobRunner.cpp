#include "JobRunner.h"

#include <QMetaObject>
#include <algorithm>

namespace peduncle::ui {

/// One started job: the runner it reports to and its Progress. Shared by the worker, the
/// runner (while it is the current job) and the calls posted for it.
struct JobRunner::Job {
  JobRunner* runner = nullptr;
  std::unique_ptr<core::Progress> progress;
};

core::Progress* JobRunner::Context::progress() const {
  return m_job->progress.get();
}

bool JobRunner::Context::cancelled() const {
  return m_job->progress->cancelled();
}

void JobRunner::Context::post(std::function<void()> fn) const {
  // The runner outlives its workers (shutdown() waits for them), so posting to it is safe.
  auto job = m_job;
  QMetaObject::invokeMethod(
      job->runner,
      [job, fn = std::move(fn)] {
        if (job->runner->m_current == job)
          fn();
      },
      Qt::QueuedConnection);
}

JobRunner::JobRunner(QObject* parent) : QObject(parent) {}

JobRunner::~JobRunner() {
  shutdown();
}

std::shared_ptr<JobRunner::Job> JobRunner::begin() {
  if (m_shutDown)
    return nullptr;
  abandon();  // the newest job supersedes the one before
  auto job = std::make_shared<Job>();
  job->runner = this;
  std::weak_ptr<Job> weak = job;
  job->progress = std::make_unique<core::Progress>([weak](double f, const std::string& m) {
    auto self = weak.lock();  // alive: the worker reporting holds it
    if (!self)
      return;
    const QString message = QString::fromStdString(m);
    QMetaObject::invokeMethod(
        self->runner,
        [self, f, message] {
          if (self->runner->m_current == self)
            emit self->runner->progress(f, message);
        },
        Qt::QueuedConnection);
  });
  m_current = job;
  return job;
}

void JobRunner::finish(const std::shared_ptr<Job>& job, std::function<void()> deliver) {
  QMetaObject::invokeMethod(
      job->runner,
      [job, deliver = std::move(deliver)] {
        JobRunner* runner = job->runner;
        if (runner->m_current != job)
          return;                   // superseded or abandoned
        runner->m_current.reset();  // before delivering: `deliver` may start the next job
        deliver();
      },
      Qt::QueuedConnection);
}

void JobRunner::track(QFuture<void> future) {
  m_futures.erase(std::remove_if(m_futures.begin(), m_futures.end(),
                                 [](const QFuture<void>& f) { return f.isFinished(); }),
                  m_futures.end());
  m_futures.push_back(std::move(future));
}

void JobRunner::cancel() {
  if (m_current)
    m_current->progress->cancel();
}

void JobRunner::abandon() {
  cancel();
  m_current.reset();
}

void JobRunner::shutdown() {
  m_shutDown = true;
  abandon();
  wait();
}

void JobRunner::wait() {
  for (auto& f : m_futures)
    f.waitForFinished();
  m_futures.clear();
}

bool JobRunner::isCancelling() const {
  return m_current && m_current->progress->cancelled();
}

}  // namespace peduncle::ui
