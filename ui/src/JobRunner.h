#pragma once

// Internal to peduncle_ui: the one way the app runs work off the GUI thread.

#include <QFuture>
#include <QObject>
#include <QString>
#include <QtConcurrent/QtConcurrent>
#include <cstdint>
#include <functional>
#include <memory>
#include <type_traits>
#include <utility>
#include <vector>

#include "peduncle/core/base/Progress.h"

namespace peduncle::ui {

/// Runs one kind of job on the global thread pool and brings its result back to the thread the
/// runner lives on (the GUI thread) through a queued call.
///
/// Only the newest job counts: start() cancels the job before it (through its core::Progress)
/// and that job's progress, posts and result are dropped. Progress reports of the current job
/// are forwarded as progress(). The worker never touches the runner's objects; everything it
/// hands back goes through the event loop. shutdown() (also run by the destructor) cancels the
/// current job and waits for every worker still running, without processing events.
class JobRunner : public QObject {
  Q_OBJECT
 public:
  struct Job;

  /// What a job's work function gets: its Progress (report + cancel flag) and a way to send
  /// partial results to the runner's thread.
  class Context {
   public:
    explicit Context(std::shared_ptr<Job> job) : m_job(std::move(job)) {}
    core::Progress* progress() const;
    bool cancelled() const;
    /// Runs `fn` on the runner's thread, unless the job was superseded or abandoned by then.
    void post(std::function<void()> fn) const;

   private:
    std::shared_ptr<Job> m_job;
  };

  explicit JobRunner(QObject* parent = nullptr);
  ~JobRunner() override;  ///< shutdown()

  /// Starts `work(Context&)` on a worker; `done(result)` runs on the runner's thread when it
  /// returns, if it is still the newest job and was not abandoned. Returns false (and runs
  /// nothing) after shutdown().
  template <typename Work, typename Done>
  bool start(Work work, Done done) {
    using Result = std::decay_t<std::invoke_result_t<Work&, Context&>>;
    auto job = begin();
    if (!job)
      return false;
    auto future =
        QtConcurrent::run([job, work = std::move(work), done = std::move(done)]() mutable {
          Context context(job);
          auto result = std::make_shared<Result>(work(context));
          finish(job, [result, done]() mutable { done(std::move(*result)); });
        });
    track(std::move(future));
    return true;
  }

  /// Asks the current job to stop (its Progress is cancelled); its result is still delivered,
  /// so the owner learns when it ended (typically with a cancelled error or flag).
  void cancel();
  /// Cancels the current job and drops whatever it still sends; isRunning() is false at once.
  void abandon();
  /// abandon(), wait(), and refuse new jobs.
  void shutdown();
  /// Blocks until every job started so far has returned (tests, shutdown). Results not yet
  /// delivered are delivered later by the event loop.
  void wait();

  /// True from start() until the current job's result was delivered (or it was abandoned).
  bool isRunning() const { return m_current != nullptr; }
  /// True when the current job was asked to stop.
  bool isCancelling() const;

 signals:
  /// A progress report of the current job (fraction in [0, 1]).
  void progress(double fraction, const QString& message);

 private:
  std::shared_ptr<Job> begin();
  void track(QFuture<void> future);
  /// Posts `deliver` to the runner's thread; it runs there if `job` is still the current one.
  static void finish(const std::shared_ptr<Job>& job, std::function<void()> deliver);

  std::shared_ptr<Job> m_current;
  uint64_t m_nextId = 0;
  bool m_shutDown = false;
  std::vector<QFuture<void>> m_futures;
};

}  // namespace peduncle::ui
