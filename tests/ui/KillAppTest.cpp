// kill -9 of the app in the middle of Ctrl+S: this test runs itself again as the app (a child
// process with PEDUNCLE_KILL_APP_CHILD naming the cloud) that opens a large ascii PCD, paints
// every point, writes its recovery file as autosave does and presses Ctrl+S. The parent kills it
// while the save's temporary file exists, at random moments, until kills have landed mid-write.
// After every kill the cloud file is the old one or the new one, whole, never torn; and the next
// start offers the recovery file, whose Restore brings the painted labels back.

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <QAction>
#include <QMessageBox>
#include <QPushButton>
#include <QSignalSpy>
#include <QStandardPaths>
#include <QSurfaceFormat>
#include <QtTest/QtTest>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <numeric>
#include <random>
#include <thread>

#include "KillSupport.h"
#include "TestSupport.h"
#include "UiTestSupport.h"
#include "peduncle/core/cloud/LabelSchema.h"
#include "peduncle/core/io/CloudIO.h"
#include "peduncle/ui/CloudView.h"
#include "peduncle/ui/LabelDocument.h"
#include "peduncle/ui/MainWindow.h"

using namespace peduncle;
namespace fs = std::filesystem;

namespace {

constexpr std::size_t kPoints = 200000;
const char* const kChildVariable = "PEDUNCLE_KILL_APP_CHILD";

/// The labels the child paints: point i becomes peduncle, pepper or other plant by i mod 3.
std::vector<uint32_t> paintedLabels(std::size_t n) {
  static const uint32_t classes[3] = {core::kPeduncle, core::kPepper, core::kOtherPlant};
  std::vector<uint32_t> labels(n);
  for (std::size_t i = 0; i < n; ++i)
    labels[i] = classes[i % 3];
  return labels;
}

/// The app, as the child: open, paint, autosave, say "ready", Ctrl+S, say "saved".
int runChild(const QString& path) {
  QStandardPaths::setTestModeEnabled(true);
  ui::MainWindow w;
  if (!test::showWindow(w, {640, 480}))
    return 2;
  if (!test::openCloud(w, path, 120000))
    return 3;
  std::vector<uint32_t> indices(w.document()->cloud().size());
  std::iota(indices.begin(), indices.end(), 0u);
  w.document()->applyEach(indices, paintedLabels(indices.size()));
  if (!w.autosaveNow())
    return 4;
  auto* save = w.findChild<QAction*>("actionSave");
  if (!save || save->shortcut() != QKeySequence(QKeySequence::Save))
    return 5;
  std::fputs("ready\n", stdout);
  std::fflush(stdout);
  QApplication::setActiveWindow(&w);  // the shortcut is the window's
  QTest::keyClick(&w, Qt::Key_S, Qt::ControlModifier);
  if (w.document()->isDirty())
    return 6;
  std::fputs("saved\n", stdout);
  std::fflush(stdout);
  return 0;
}

struct Child {
  pid_t pid = -1;
  int out = -1;  ///< the child's stdout
};

/// This test's own executable as the app child, its stdout on a pipe (posix_spawn: no code runs
/// between fork and exec in this multi-threaded process).
Child startChild(const std::string& cloud) {
  static const std::string self = fs::read_symlink("/proc/self/exe").string();
  int fds[2];
  if (pipe(fds) != 0)
    return {};
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addclose(&actions, fds[0]);
  posix_spawn_file_actions_adddup2(&actions, fds[1], 1);
  posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  std::vector<std::string> env;
  for (char** e = environ; *e; ++e)
    env.emplace_back(*e);
  env.push_back(std::string(kChildVariable) + "=" + cloud);
  std::vector<char*> envp, argv = {const_cast<char*>(self.c_str()), nullptr};
  for (auto& e : env)
    envp.push_back(e.data());
  envp.push_back(nullptr);
  Child child;
  if (posix_spawn(&child.pid, self.c_str(), &actions, nullptr, argv.data(), envp.data()) != 0)
    child.pid = -1;
  posix_spawn_file_actions_destroy(&actions);
  close(fds[1]);
  child.out = fds[0];
  return child;
}

/// Reads the child's stdout up to `word` (false when it ends first).
bool readUntil(int fd, const std::string& word) {
  std::string seen;
  char c;
  while (read(fd, &c, 1) == 1) {
    seen += c;
    if (seen.find(word) != std::string::npos)
      return true;
  }
  return false;
}

}  // namespace

class KillAppTest : public QObject {
  Q_OBJECT
 private slots:
  void initTestCase() { QStandardPaths::setTestModeEnabled(true); }
  void init() { test::resetAppState(); }

  void ctrlSKilledMidWriteLeavesAWholeFileAndRecoveryRestoresTheStrokes() {
    test::TempDir dir;
    const std::string cloud = dir.file("large.pcd");
    const auto original = test::makeCloud(kPoints, false);
    core::WriteOptions ascii;
    ascii.ascii = true;
    auto writeOld = [&] { return core::writeCloud(cloud, original, ascii).ok(); };
    const std::vector<uint32_t> painted = paintedLabels(kPoints);
    QVERIFY(original.labels() != painted);

    // One save to completion: how long its temporary file exists (only to spread the kills).
    QVERIFY(writeOld());
    Child first = startChild(cloud);
    QVERIFY(first.pid > 0);
    QVERIFY(readUntil(first.out, "ready"));
    int status = 0;
    long writing = test::temporaryLifetime(first.pid, cloud, status);
    close(first.out);
    QVERIFY2(WIFEXITED(status) && WEXITSTATUS(status) == 0,
             qPrintable(QString("the app child ended with status %1").arg(status)));
    QVERIFY2(writing > 0, "never saw the save's temporary file");
    QVERIFY(core::readCloud(cloud).value().cloud.labels() == painted);
    writing = std::max<long>(writing, 1000);

    std::mt19937 rng(17);
    std::uniform_int_distribution<long> delay(0, writing);
    int attempts = 0, midWrite = 0, sawOld = 0, sawNew = 0, restored = 0;
    for (; attempts < 10 && (midWrite < 2 || attempts < 3); ++attempts) {
      test::resetAppState();
      QVERIFY(writeOld());
      Child child = startChild(cloud);
      QVERIFY(readUntil(child.out, "ready"));
      if (test::waitForTemporary(child.pid, cloud, status)) {  // else it saved and quit
        std::this_thread::sleep_for(std::chrono::microseconds(delay(rng)));
        midWrite += test::killMidWrite(child.pid, cloud);
      }
      close(child.out);
      auto r = core::readCloud(cloud);
      QVERIFY2(r.ok(), r.ok() ? "" : r.error().message().c_str());
      const auto& labels = r.value().cloud.labels();
      QCOMPARE(labels.size(), kPoints);
      const bool isNew = labels == painted;
      QVERIFY2(isNew || labels == original.labels(), "a torn file");
      (isNew ? sawNew : sawOld)++;
      if (isNew)
        continue;
      // The old file: the next start offers the recovery file, and Restore brings the strokes.
      ui::MainWindow next;
      QVERIFY(test::showWindow(next, {640, 480}));
      QSignalSpy loaded(&next, &ui::MainWindow::cloudLoaded);
      next.checkRecovery();
      auto* box = next.findChild<QMessageBox*>("recoveryDialog");
      QVERIFY(box && box->isVisible());
      box->findChild<QPushButton*>("restoreButton")->click();
      QVERIFY(loaded.count() > 0 || loaded.wait(120000));
      QVERIFY(next.document()->cloud().labels() == painted);
      QVERIFY(next.document()->isDirty());
      ++restored;
      next.document()->discardChanges();
    }
    qInfo(
        "%d kills, %d mid-write (the save's temporary file lives %ld us); the file was the old "
        "one %d times (recovery restored the strokes %d times), the new one %d",
        attempts, midWrite, writing, sawOld, restored, sawNew);
    QVERIFY2(midWrite >= 1, "no kill landed mid-write");
  }
};

int main(int argc, char** argv) {
  QSurfaceFormat::setDefaultFormat(peduncle::ui::CloudView::defaultSurfaceFormat());
  QApplication app(argc, argv);
  QApplication::setOrganizationName("PeduncleStudioTests");
  if (const char* cloud = std::getenv(kChildVariable))
    return runChild(QString::fromLocal8Bit(cloud));
  KillAppTest test;
  return QTest::qExec(&test, argc, argv);
}

#include "KillAppTest.moc"
