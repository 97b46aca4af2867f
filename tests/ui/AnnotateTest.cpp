// The scripted annotator (tests/bench/Annotator.h) on one test cloud of the paper preset,
// driving the real window: the policy named on the command line (brush, tools or assist)
// reaches the IoU targets (pepper 0.95, peduncle 0.90) within its cap, and two runs
// from the unlabelled cloud in fresh windows take the same actions to the same labels (over
// the first actions, so that the check stays short).

#include <QSignalSpy>
#include <QSurfaceFormat>
#include <QtTest/QtTest>
#include <cstring>

#include "Annotator.h"
#include "TestSupport.h"
#include "UiTestSupport.h"
#include "peduncle/ui/CloudView.h"
#include "peduncle/ui/LabelDocument.h"
#include "peduncle/ui/MainWindow.h"

using namespace peduncle;

namespace {

bench::Policy g_policy = bench::Policy::Tools;

/// The cap per pepper each policy must reach the targets within (the bench's figures:
/// brush 151 actions did not quite reach them on this cloud, tools 70).
int capFor(bench::Policy p) {
  return p == bench::Policy::Brush ? 250 : p == bench::Policy::Tools ? 120 : 60;
}

struct Run {
  bench::CloudOutcome outcome;
  std::vector<uint32_t> labels;
};

Run annotate(const bench::AnnotationCloud& cloud, int cap) {
  test::resetAppState();
  ui::MainWindow window;
  Run run;
  if (!test::showWindow(window, {1280, 860}) ||
      !test::openCloud(window, QString::fromStdString(cloud.path)))
    return run;
  window.view()->renderNow();
  bench::Annotator annotator(window, g_policy, cap);
  run.outcome = annotator.annotate(cloud.id, cloud.truth, cloud.peppers);
  run.labels = window.document()->cloud().labels();
  return run;
}

}  // namespace

class AnnotateTest : public QObject {
  Q_OBJECT
 private slots:
  void reachesTheTargetsWithinItsCap() {
    test::TempDir dir;
    const auto clouds = bench::writeAnnotationClouds(dir.path().string(), 1, 0);
    QCOMPARE(clouds.size(), std::size_t(1));
    const Run run = annotate(clouds[0], capFor(g_policy));
    const auto& o = run.outcome;
    qInfo("%s: %d actions, IoU pepper %.3f peduncle %.3f other %.3f", bench::policyName(g_policy),
          o.actions, o.iouPepper, o.iouPeduncle, o.iouOther);
    QVERIFY2(
        o.reached,
        qPrintable(
            QString("%1 actions, IoU %2 / %3").arg(o.actions).arg(o.iouPepper).arg(o.iouPeduncle)));
    QVERIFY(o.iouPepper >= 0.95 && o.iouPeduncle >= 0.90);
    QVERIFY(o.actions <= capFor(g_policy));
  }

  void repeatsExactly() {
    test::TempDir dir;
    const auto clouds = bench::writeAnnotationClouds(dir.path().string(), 1, 0);
    QCOMPARE(clouds.size(), std::size_t(1));
    const Run a = annotate(clouds[0], 12), b = annotate(clouds[0], 12);
    QVERIFY(a.outcome.actions > 0);
    QCOMPARE(a.outcome.actions, b.outcome.actions);
    QVERIFY(a.outcome.byKind == b.outcome.byKind);
    QVERIFY(a.labels == b.labels);
  }
};

int main(int argc, char** argv) {
  // The policy comes first: --policy NAME; the rest goes to QtTest.
  std::vector<char*> rest{argv[0]};
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--policy") == 0 && i + 1 < argc) {
      const auto p = bench::parsePolicy(argv[++i]);
      if (!p)
        return 2;
      g_policy = *p;
    } else {
      rest.push_back(argv[i]);
    }
  }
  int n = int(rest.size());
  QSurfaceFormat::setDefaultFormat(ui::CloudView::defaultSurfaceFormat());
  QStandardPaths::setTestModeEnabled(true);
  QApplication app(n, rest.data());
  AnnotateTest test;
  return QTest::qExec(&test, n, rest.data());
}

#include "AnnotateTest.moc"
