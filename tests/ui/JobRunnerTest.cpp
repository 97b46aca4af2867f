// The job runner every background job of the app goes through: newest-only delivery, cancel on
// supersede, progress and partial results on the GUI thread, shutdown with a running job.

#include <QElapsedTimer>
#include <QSignalSpy>
#include <QTest>
#include <QThread>
#include <atomic>
#include <chrono>
#include <memory>
#include <thread>

#include "JobRunner.h"

using peduncle::ui::JobRunner;

namespace {

/// Runs until cancelled (or `limitMs` passed); returns `value`. Sets `sawCancel` when it saw it.
auto waitForCancel(int value, std::shared_ptr<std::atomic<bool>> sawCancel, int limitMs = 20000) {
  return [value, sawCancel, limitMs](JobRunner::Context& job) {
    QElapsedTimer timer;
    timer.start();
    while (!job.cancelled() && timer.elapsed() < limitMs)
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    if (sawCancel)
      sawCancel->store(job.cancelled());
    return value;
  };
}

}  // namespace

class JobRunnerTest : public QObject {
  Q_OBJECT

 private slots:
  void deliversTheResultOnTheRunnersThread() {
    JobRunner runner;
    int result = 0;
    QThread* deliveredOn = nullptr;
    QThread* workedOn = nullptr;
    QVERIFY(runner.start(
        [&workedOn](JobRunner::Context&) {
          workedOn = QThread::currentThread();
          return 42;
        },
        [&](int r) {
          result = r;
          deliveredOn = QThread::currentThread();
        }));
    QVERIFY(runner.isRunning());
    QTRY_COMPARE(result, 42);
    QVERIFY(!runner.isRunning());
    QCOMPARE(deliveredOn, QThread::currentThread());
    QVERIFY(workedOn != QThread::currentThread());
  }

  void onlyTheNewestJobIsDeliveredAndTheOlderIsCancelled() {
    JobRunner runner;
    std::vector<int> delivered;
    auto firstSawCancel = std::make_shared<std::atomic<bool>>(false);
    runner.start(waitForCancel(1, firstSawCancel), [&](int r) { delivered.push_back(r); });
    QTest::qWait(20);  // let the first job start
    runner.start([](JobRunner::Context&) { return 2; }, [&](int r) { delivered.push_back(r); });
    QTRY_COMPARE(delivered.size(), std::size_t(1));
    runner.wait();
    QTest::qWait(50);  // the first job's result, posted late, must not arrive either
    QCOMPARE(delivered, std::vector<int>{2});
    QVERIFY(firstSawCancel->load());
  }

  void aBurstOfJobsDeliversTheLastOnly() {
    JobRunner runner;
    std::vector<int> delivered;
    for (int i = 0; i < 20; ++i)
      runner.start([i](JobRunner::Context&) { return i; }, [&](int r) { delivered.push_back(r); });
    runner.wait();
    QTRY_VERIFY(!runner.isRunning());
    QTest::qWait(20);
    QCOMPARE(delivered, std::vector<int>{19});
  }

  void cancelStillDeliversAbandonDoesNot() {
    JobRunner runner;
    int delivered = 0;
    auto saw = std::make_shared<std::atomic<bool>>(false);
    runner.start(waitForCancel(7, saw), [&](int r) { delivered = r; });
    QTest::qWait(20);
    runner.cancel();
    QVERIFY(runner.isCancelling());
    QTRY_COMPARE(delivered, 7);
    QVERIFY(saw->load());

    delivered = 0;
    saw->store(false);
    runner.start(waitForCancel(8, saw), [&](int r) { delivered = r; });
    QTest::qWait(20);
    runner.abandon();
    QVERIFY(!runner.isRunning());
    runner.wait();
    QTest::qWait(50);
    QCOMPARE(delivered, 0);
    QVERIFY(saw->load());
  }

  void forwardsProgressOfTheCurrentJobOnly() {
    JobRunner runner;
    QSignalSpy spy(&runner, &JobRunner::progress);
    QThread* reportedOn = nullptr;
    connect(&runner, &JobRunner::progress, this,
            [&reportedOn] { reportedOn = QThread::currentThread(); });
    auto release = std::make_shared<std::atomic<bool>>(false);
    // The first job reports once, waits to be superseded, then reports again: the second
    // report belongs to a stale job and is dropped.
    runner.start(
        [release](JobRunner::Context& job) {
          job.progress()->report(0.25, "first");
          while (!release->load())
            std::this_thread::sleep_for(std::chrono::milliseconds(2));
          job.progress()->report(0.75, "stale");
          return 0;
        },
        [](int) {});
    QTRY_COMPARE(spy.count(), 1);
    QCOMPARE(spy.at(0).at(0).toDouble(), 0.25);
    QCOMPARE(spy.at(0).at(1).toString(), QString("first"));
    QCOMPARE(reportedOn, QThread::currentThread());
    bool done = false;
    runner.start(
        [](JobRunner::Context& job) {
          job.progress()->report(0.5, "second");
          return 0;
        },
        [&done](int) { done = true; });
    release->store(true);
    QTRY_VERIFY(done);
    runner.wait();
    QTest::qWait(50);
    QCOMPARE(spy.count(), 2);
    QCOMPARE(spy.at(1).at(1).toString(), QString("second"));
  }

  void postsPartialResultsOfTheCurrentJob() {
    JobRunner runner;
    std::vector<int> rows;
    bool ended = false;
    // Rows posted in order arrive in order, on this thread, before the result.
    runner.start(
        [&rows](JobRunner::Context& job) {
          for (int i = 0; i < 5; ++i)
            job.post([i, &rows] { rows.push_back(i); });
          return 0;
        },
        [&](int) {
          ended = true;
          QCOMPARE(rows.size(), std::size_t(5));
        });
    QTRY_VERIFY(ended);
    QCOMPARE(rows, (std::vector<int>{0, 1, 2, 3, 4}));
    // Posts of an abandoned job are dropped.
    rows.clear();
    auto release = std::make_shared<std::atomic<bool>>(false);
    runner.start(
        [&rows, release](JobRunner::Context& job) {
          while (!release->load())
            std::this_thread::sleep_for(std::chrono::milliseconds(2));
          job.post([&rows] { rows.push_back(99); });
          return 0;
        },
        [](int) {});
    runner.abandon();
    release->store(true);
    runner.wait();
    QTest::qWait(50);
    QVERIFY(rows.empty());
  }

  void shutdownCancelsAndWaitsForARunningJob() {
    auto runner = std::make_unique<JobRunner>();
    int delivered = 0;
    auto saw = std::make_shared<std::atomic<bool>>(false);
    auto finished = std::make_shared<std::atomic<bool>>(false);
    auto job = waitForCancel(3, saw);
    runner->start(
        [job, finished](JobRunner::Context& context) mutable {
          const int r = job(context);
          finished->store(true);
          return r;
        },
        [&delivered](int r) { delivered = r; });
    QTest::qWait(20);
    QElapsedTimer timer;
    timer.start();
    runner->shutdown();
    QVERIFY(timer.elapsed() < 5000);  // cancelled, not run to its 20 s limit
    QVERIFY(finished->load());        // waited for
    QVERIFY(saw->load());
    QVERIFY(!runner->isRunning());
    QVERIFY(!runner->start([](JobRunner::Context&) { return 1; },
                           [&delivered](int r) { delivered = r; }));
    QTest::qWait(50);
    QCOMPARE(delivered, 0);
  }

  void destroyingTheRunnerWaitsForItsJob() {
    auto saw = std::make_shared<std::atomic<bool>>(false);
    auto finished = std::make_shared<std::atomic<bool>>(false);
    bool delivered = false;
    {
      JobRunner runner;
      auto job = waitForCancel(4, saw);
      runner.start(
          [job, finished](JobRunner::Context& context) mutable {
            const int r = job(context);
            std::this_thread::sleep_for(std::chrono::milliseconds(50));  // posts after cancel
            context.progress()->report(1.0, "late");
            finished->store(true);
            return r;
          },
          [&delivered](int) { delivered = true; });
      QTest::qWait(20);
    }
    QVERIFY(finished->load());
    QVERIFY(saw->load());
    QTest::qWait(50);  // nothing posted to the dead runner runs
    QVERIFY(!delivered);
  }
};

QTEST_GUILESS_MAIN(JobRunnerTest)
#include "JobRunnerTest.moc"
