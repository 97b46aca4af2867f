// GUI tests of Assist. On a synthetic pepper with a few labelled points: proposals appear for
// the unlabelled points, Shift+A over a proposed point labels its cluster only (painted labels
// kept, the rest of the proposal still shown), Ctrl+Z takes it back, and A accepts the rest.
// With a dataset open: an unlabelled cloud gets proposals learnt from the unopened ones.

#include <QAction>
#include <QSignalSpy>
#include <QStandardPaths>
#include <QSurfaceFormat>
#include <QtTest/QtTest>
#include <filesystem>

#include "TestSupport.h"
#include "UiTestSupport.h"
#include "peduncle/core/cloud/LabelSchema.h"
#include "peduncle/core/io/CloudIO.h"
#include "peduncle/core/label/OneClick.h"
#include "peduncle/core/synth/Synth.h"
#include "peduncle/ui/AssistController.h"
#include "peduncle/ui/CloudView.h"
#include "peduncle/ui/LabelDocument.h"
#include "peduncle/ui/MainWindow.h"

using namespace peduncle;

class AssistTest : public QObject {
  Q_OBJECT
 private slots:
  void initTestCase() { QStandardPaths::setTestModeEnabled(true); }
  void init() { test::resetAppState(); }

  void acceptOneClusterLabelsTheClusterUnderThePointerOnly() {
    // Every eighth point keeps its label: enough for the model, most points left to propose.
    core::SynthParams params;
    params.seed = 1201;
    const core::LabeledCloud truth = core::generatePepperCloud(params);
    core::LabeledCloud cloud = truth;
    std::vector<uint32_t> labels(truth.size(), core::kUnlabelled);
    for (std::size_t i = 0; i < truth.size(); i += 8)
      labels[i] = truth.labels()[i];
    cloud.labels() = labels;
    test::TempDir dir;
    const std::string path = dir.file("few-labels.ply");
    QVERIFY(core::writeCloud(path, cloud).ok());

    ui::MainWindow window;
    QVERIFY(test::showWindow(window, {1400, 900}));
    QVERIFY(test::openCloud(window, QString::fromStdString(path)));
    window.view()->renderNow();
    auto* assist = window.assist();
    window.findChild<QAction*>("actionAssistPropose")->setChecked(true);
    QTRY_VERIFY_WITH_TIMEOUT(assist->proposedPoints() > 0 && assist->isIdle(), 120000);
    const std::vector<uint32_t> before = window.document()->cloud().labels();
    const std::vector<uint32_t> proposal = assist->proposal();

    // Hover a visible proposed pepper point of a sizeable cluster (not a stray point) and
    // press Shift+A (the menu action).
    QPoint at(-1, -1);
    std::vector<uint32_t> cluster;
    for (uint32_t i = 0; i < proposal.size() && at.x() < 0; i += 7) {
      if (proposal[i] != core::kPepper)
        continue;
      const QPoint q = window.view()->projectPoint(cloud.positions()[i]);
      if (q.x() < 0 || window.view()->pointAt(q) != int64_t(i))
        continue;
      cluster = core::proposalCluster(cloud.positions(), proposal, i);
      if (cluster.size() >= 100)
        at = q;
    }
    QVERIFY(at.x() >= 0);
    test::moveMouse(window.view(), at);
    window.findChild<QAction*>("actionAssistAcceptCluster")->trigger();
    const std::vector<uint32_t> after = window.document()->cloud().labels();
    std::size_t changed = 0;
    for (std::size_t i = 0; i < after.size(); ++i) {
      if (after[i] == before[i])
        continue;
      ++changed;
      QCOMPARE(before[i], core::kUnlabelled);  // painted labels kept
      QCOMPARE(after[i], proposal[i]);
      QVERIFY(std::binary_search(cluster.begin(), cluster.end(), uint32_t(i)));
    }
    QVERIFY2(changed >= 100,
             qPrintable(QString("%1 changed, cluster %2").arg(changed).arg(cluster.size())));
    std::size_t proposedBefore = 0;
    for (uint32_t p : proposal)
      proposedBefore += p != 0;
    QVERIFY2(changed < proposedBefore, "one cluster, not the whole proposal");
    // The rest of the proposal is still shown (until the re-proposal replaces it).
    QVERIFY(assist->proposedPoints() > 0);

    // One undo step.
    auto* undo = window.findChild<QAction*>("actionUndo");
    undo->trigger();
    QVERIFY(window.document()->cloud().labels() == before);

    // A over the same proposal labels every proposed point.
    QTRY_VERIFY_WITH_TIMEOUT(assist->proposedPoints() > 0 && assist->isIdle(), 120000);
    const std::size_t proposed = assist->proposedPoints();
    const std::size_t accepted = assist->acceptAll();
    QCOMPARE(accepted, proposed);
    std::size_t unlabelled = 0;
    for (uint32_t l : window.document()->cloud().labels())
      unlabelled += l == core::kUnlabelled;
    QVERIFY2(unlabelled < cloud.size() / 10, qPrintable(QString::number(unlabelled)));
  }

  void aDatasetsLabelledCloudsProposeForAnUnlabelledOne() {
    // The sample dataset with its second cloud unlabelled: opened with the dataset, it gets
    // proposals learnt from the other, unopened clouds alone.
    test::TempDir dir;
    for (const auto& e : std::filesystem::directory_iterator(PEDUNCLE_SAMPLE_DIR))
      std::filesystem::copy_file(e.path(), dir.file(e.path().filename().string()));
    const std::string path = dir.file("sample_02_red.ply");
    const core::LabeledCloud truth = core::readCloud(path).value().cloud;
    core::LabeledCloud blank = truth;
    std::fill(blank.labels().begin(), blank.labels().end(), core::kUnlabelled);
    QVERIFY(core::writeCloud(path, blank).ok());

    ui::MainWindow window;
    QVERIFY(test::showWindow(window, {1400, 900}));
    QVERIFY(window.openDataset(QString::fromStdString(dir.file("manifest.json"))));
    QVERIFY(test::openCloud(window, QString::fromStdString(path)));
    auto* assist = window.assist();
    window.findChild<QAction*>("actionAssistPropose")->setChecked(true);
    QTRY_VERIFY_WITH_TIMEOUT(assist->isIdle() && assist->proposedPoints() > 0, 180000);
    QCOMPARE(assist->datasetCloudsLearnt(), std::size_t(5));
    QVERIFY2(assist->summary().contains("5 cloud(s) of the dataset"),
             qPrintable(assist->summary()));
    // Every point unlabelled, every point proposed; the fruit and the rest mostly right.
    QCOMPARE(assist->proposedPoints(), truth.size());
    std::size_t pepper = 0, pepperRight = 0, other = 0, otherRight = 0;
    for (std::size_t i = 0; i < truth.size(); ++i) {
      if (truth.labels()[i] == core::kPepper) {
        ++pepper;
        pepperRight += assist->proposal()[i] == core::kPepper;
      } else if (truth.labels()[i] == core::kOtherPlant) {
        ++other;
        otherRight += assist->proposal()[i] == core::kOtherPlant;
      }
    }
    QVERIFY2(pepperRight > pepper * 8 / 10,
             qPrintable(QString("%1 of %2").arg(pepperRight).arg(pepper)));
    QVERIFY2(otherRight > other * 8 / 10,
             qPrintable(QString("%1 of %2").arg(otherRight).arg(other)));
  }
};

int main(int argc, char** argv) {
  QSurfaceFormat::setDefaultFormat(peduncle::ui::CloudView::defaultSurfaceFormat());
  QApplication app(argc, argv);
  QApplication::setOrganizationName("PeduncleStudioAssistTests");
  AssistTest test;
  return QTest::qExec(&test, argc, argv);
}

#include "AssistTest.moc"
