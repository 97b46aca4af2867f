// Soak: the app on a copy of the sample dataset, driven at random for a while (the environment's
// PEDUNCLE_SOAK_SECONDS, else PEDUNCLE_SOAK_DEFAULT_SECONDS: 60 in CTest's Release build, 120
// under the sanitizers, 30 minutes as the benchmark peduncle_bench_soak): mouse strokes with
// random classes, undo and redo, saves, cloud switches, trainings cancelled at a random moment
// (some let finish), live mode on and off. It must not crash (nor report, under the sanitizers)
// and its memory must stay flat after the warm-up (the first quarter of the run): the resident
// set's growth from the end of the warm-up to the end is bounded.

#include <QCheckBox>
#include <QElapsedTimer>
#include <QMessageBox>
#include <QPushButton>
#include <QSignalSpy>
#include <QSpinBox>
#include <QStandardPaths>
#include <QSurfaceFormat>
#include <QtTest/QtTest>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>

#include <malloc.h>

#include "TestSupport.h"
#include "UiTestSupport.h"
#include "peduncle/ui/CloudView.h"
#include "peduncle/ui/DetectorController.h"
#include "peduncle/ui/LabelDocument.h"
#include "peduncle/ui/MainWindow.h"
#include "peduncle/ui/TrainPanel.h"

#ifndef PEDUNCLE_SOAK_DEFAULT_SECONDS
#define PEDUNCLE_SOAK_DEFAULT_SECONDS 60
#endif

using namespace peduncle;

namespace {

/// Resident set size now, in KiB (/proc/self/statm).
long residentKiB() {
  std::ifstream statm("/proc/self/statm");
  long size = 0, resident = 0;
  statm >> size >> resident;
  return resident * (sysconf(_SC_PAGESIZE) / 1024);
}

/// Bytes malloc has handed out and not had back (arenas and mmapped blocks), in KiB. Against the
/// resident set it tells a leak (both grow) from fragmentation or memory outside malloc (only the
/// resident set grows).
long heapInUseKiB() {
  const struct mallinfo2 info = mallinfo2();
  return static_cast<long>((info.uordblks + info.hblkhd) / 1024);
}

/// Bytes malloc holds free in its arenas (not given back to the system), in KiB: resident, but
/// no leak.
long heapFreeHeldKiB() {
  return static_cast<long>(mallinfo2().fordblks / 1024);
}

double soakSeconds() {
  if (const char* s = std::getenv("PEDUNCLE_SOAK_SECONDS"))
    return std::atof(s);
  return PEDUNCLE_SOAK_DEFAULT_SECONDS;
}

}  // namespace

class SoakTest : public QObject {
  Q_OBJECT
 private slots:
  void initTestCase() { QStandardPaths::setTestModeEnabled(true); }
  void init() { test::resetAppState(); }

  void randomSessionStaysUpWithFlatMemory() {
    test::TempDir dir;
    for (const auto& e : std::filesystem::directory_iterator(PEDUNCLE_SAMPLE_DIR))
      std::filesystem::copy_file(e.path(), dir.file(e.path().filename().string()));
    ui::MainWindow w;
    w.resize(1200, 800);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QSignalSpy loaded(&w, &ui::MainWindow::cloudLoaded);
    QVERIFY(w.openDataset(QString::fromStdString(dir.file("manifest.json"))));
    QVERIFY(loaded.count() > 0 || loaded.wait(60000));
    // Trainings of seconds: the paper's settings on few samples.
    w.trainPanel()->setPreset("paper");
    w.trainPanel()->findChild<QSpinBox*>("trainMaxSamples")->setValue(600);
    auto* live = w.trainPanel()->findChild<QCheckBox*>("liveMode");
    auto* cancel = w.trainPanel()->findChild<QPushButton*>("trainCancel");
    QVERIFY(live && cancel);

    // Dialogs the session raises (a training without positives after the strokes erased them, a
    // question about unsaved labels) are answered as they come: modal ones with Save, the
    // others closed. Counted, not failures.
    int dialogs = 0;
    QTimer answer;
    connect(&answer, &QTimer::timeout, [&] {
      if (auto* box = qobject_cast<QMessageBox*>(QApplication::activeModalWidget())) {
        ++dialogs;
        if (auto* save = box->button(QMessageBox::Save))
          save->click();
        else
          box->accept();
      }
      for (auto* box : w.findChildren<QMessageBox*>())
        if (box->isVisible()) {
          ++dialogs;
          box->accept();
        }
    });
    answer.start(50);

    const double seconds = soakSeconds();
    std::mt19937 rng(17);
    auto uniform = [&](int n) { return static_cast<int>(rng() % static_cast<unsigned>(n)); };
    enum { Stroke, Undo, Redo, Save, Switch, Train, Live, Kinds };
    const char* names[Kinds] = {"strokes",  "undos",     "redos",       "saves",
                                "switches", "trainings", "live toggles"};
    int done[Kinds] = {};
    QElapsedTimer clock;
    clock.start();
    long afterWarmUp = 0, peakAfter = 0, heapAfterWarmUp = 0;
    qint64 nextTrace = 0;
    while (clock.elapsed() < seconds * 1000) {
      QApplication::setActiveWindow(&w);
      ui::CloudView* view = w.view();
      const int roll = uniform(20);
      const int kind = roll < 8    ? Stroke
                       : roll < 10 ? Undo
                       : roll < 12 ? Redo
                       : roll < 14 ? Save
                       : roll < 16 ? Switch
                       : roll < 18 ? Train
                                   : Live;
      switch (kind) {
        case Stroke: {
          QTest::keyClick(view, Qt::Key_B);
          QTest::keyClick(view, static_cast<Qt::Key>(Qt::Key_0 + uniform(4)));
          std::vector<QPoint> points;
          QPoint p(uniform(view->width()), uniform(view->height()));
          for (int k = 0; k < 2 + uniform(6); ++k) {
            points.push_back(p);
            p += QPoint(uniform(41) - 20, uniform(41) - 20);
          }
          test::stroke(view, points);
          break;
        }
        case Undo:
          if (w.document())
            w.document()->undo();
          break;
        case Redo:
          if (w.document())
            w.document()->redo();
          break;
        case Save:
          if (!w.isLoading())
            QVERIFY(w.saveLabels());
          break;
        case Switch:
          if (!w.isLoading()) {
            const int before = loaded.count();
            if (w.stepCloud(uniform(2) ? 1 : -1))
              QVERIFY(loaded.count() > before || loaded.wait(60000));
          }
          break;
        case Train:
          if (!w.detector()->isTraining()) {
            w.startTraining();
            QTest::qWait(uniform(1500));
            if (w.detector()->isTraining() && uniform(4) != 0)
              cancel->click();
          }
          break;
        case Live:
          live->setChecked(!live->isChecked());
          break;
      }
      ++done[kind];
      QTest::qWait(uniform(40));
      if (clock.elapsed() >= seconds * 250) {
        const long rss = residentKiB();
        if (afterWarmUp == 0) {
          afterWarmUp = rss;
          heapAfterWarmUp = heapInUseKiB();
        }
        peakAfter = std::max(peakAfter, rss);
      }
      // A line a minute: where the memory goes over a long run.
      if (clock.elapsed() >= nextTrace) {
        qInfo(
            "%5.0f s: resident %ld KiB, malloc in use %ld KiB, free in its arenas %ld KiB, "
            "%d strokes, %d switches",
            clock.elapsed() / 1000.0, residentKiB(), heapInUseKiB(), heapFreeHeldKiB(),
            done[Stroke], done[Switch]);
        nextTrace += 60000;
      }
    }
    live->setChecked(false);
    if (w.detector()->isTraining())
      cancel->click();
    w.detector()->waitForJobs();
    QTRY_VERIFY_WITH_TIMEOUT(!w.isLoading(), 60000);
    QTest::qWait(200);
    const long end = residentKiB(), heapEnd = heapInUseKiB();
    QString summary;
    for (int k = 0; k < Kinds; ++k)
      summary += QString("%1 %2, ").arg(done[k]).arg(names[k]);
    qInfo(
        "%.0f s: %s%d dialogs; resident %ld KiB after the warm-up, at most %ld KiB after it, "
        "%ld KiB at the end; malloc in use %ld KiB after the warm-up, %ld KiB at the end",
        seconds, qPrintable(summary), dialogs, afterWarmUp, peakAfter, end, heapAfterWarmUp,
        heapEnd);
    QVERIFY(done[Stroke] > 0 && done[Switch] > 0 && done[Train] > 0 && done[Live] > 0);
    // Flat: a leak of one cloud's worth of memory per switch or training would exceed this.
    QVERIFY2(
        end - afterWarmUp <= 64 * 1024,
        qPrintable(
            QString("the resident set grew by %1 KiB after the warm-up").arg(end - afterWarmUp)));
  }
};

int main(int argc, char** argv) {
  // QtTest ends a test function after 5 minutes unless told otherwise: the 30-minute run was
  // cut at 300 s. The session's length plus 10 minutes for the setup and the last training.
  if (!qEnvironmentVariableIsSet("QTEST_FUNCTION_TIMEOUT"))
    qputenv("QTEST_FUNCTION_TIMEOUT",
            QByteArray::number(static_cast<qint64>((soakSeconds() + 600) * 1000)));
  QSurfaceFormat::setDefaultFormat(peduncle::ui::CloudView::defaultSurfaceFormat());
  QApplication app(argc, argv);
  QApplication::setOrganizationName("PeduncleStudioSoakTests");
  SoakTest test;
  return QTest::qExec(&test, argc, argv);
}

#include "SoakTest.moc"
