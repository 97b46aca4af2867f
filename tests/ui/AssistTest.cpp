// GUI tests of Assist. On a synthetic pepper with a few labelled points: proposals appear for
// the unlabelled points, Shift+A over a proposed point labels its cluster only (painted labels
// kept, the rest of the proposal still shown), Ctrl+Z takes it back, and A accepts the rest.
// With a dataset open: an unlabelled cloud gets proposals learnt from the unopened ones.
// One click: U over a green pepper labels its fruit, J over its stalk the peduncle (what core's
// pickStalk gives, never the labelled fruit), each one undo step.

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
#include "peduncle/core/io/TruthFile.h"
#include "peduncle/core/label/OneClick.h"
#include "peduncle/core/synth/Synth.h"
#include "peduncle/core/synth/SynthDataset.h"
#include "peduncle/ui/AssistController.h"
#include "peduncle/ui/CloudView.h"
#include "peduncle/ui/LabelDocument.h"
#include "peduncle/ui/MainWindow.h"

using namespace peduncle;

namespace {

/// Writes `cloud` as `name` in `dir` and opens it in a shown, rendered window.
bool openWritten(ui::MainWindow& window, const test::TempDir& dir, const std::string& name,
                 const core::LabeledCloud& cloud) {
  const std::string path = dir.file(name);
  if (!core::writeCloud(path, cloud).ok() || !test::showWindow(window, {1400, 900}) ||
      !test::openCloud(window, QString::fromStdString(path)))
    return false;
  window.view()->renderNow();
  return true;
}

}  // namespace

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
    ui::MainWindow window;
    QVERIFY(openWritten(window, dir, "few-labels.ply", cloud));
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

  void oneClickFruitThenPeduncleLabelAGreenPepper() {
    // A green pepper in heavy clutter, unlabelled: the fruit, stalk, stem, leaves and a
    // neighbouring fruit all green. U over the fruit, then J over the peduncle, as a user does.
    core::SynthParams params;
    params.seed = 41;
    params.colour = core::PepperColour::Green;
    params.clutter = core::Clutter::High;
    core::LabeledCloud cloud = core::generatePepperCloud(params);
    const std::vector<uint32_t> truth = cloud.labels();
    std::fill(cloud.labels().begin(), cloud.labels().end(), core::kUnlabelled);
    test::TempDir dir;
    ui::MainWindow window;
    QVERIFY(openWritten(window, dir, "green.ply", cloud));
    auto* assist = window.assist();
    // The visible point of class `cls` nearest the middle of that class's visible points.
    auto visibleOf = [&](uint32_t cls) {
      std::vector<std::pair<QPoint, uint32_t>> seen;
      QPointF mean(0, 0);
      for (uint32_t i = 0; i < truth.size(); ++i) {
        if (truth[i] != cls)
          continue;
        const QPoint q = window.view()->projectPoint(cloud.positions()[i]);
        if (q.x() >= 0 && window.view()->pointAt(q) == int64_t(i)) {
          seen.emplace_back(q, i);
          mean += QPointF(q);
        }
      }
      QPoint best(-1, -1);
      if (seen.empty())
        return best;
      mean /= double(seen.size());
      double bestD = 1e18;
      for (const auto& [q, i] : seen) {
        const double d = QLineF(QPointF(q), mean).length();
        if (d < bestD) {
          bestD = d;
          best = q;
        }
      }
      return best;
    };
    auto iou = [&](uint32_t cls) {
      std::size_t both = 0, either = 0;
      const auto& l = window.document()->cloud().labels();
      for (std::size_t i = 0; i < l.size(); ++i) {
        both += l[i] == cls && truth[i] == cls;
        either += l[i] == cls || truth[i] == cls;
      }
      return either ? double(both) / double(either) : 0.0;
    };
    const QPoint fruitAt = visibleOf(core::kPepper);
    QVERIFY(fruitAt.x() >= 0);
    test::moveMouse(window.view(), fruitAt);
    window.findChild<QAction*>("actionAssistFruit")->trigger();
    QTRY_VERIFY_WITH_TIMEOUT(!assist->isBusy(), 30000);
    QVERIFY2(iou(core::kPepper) >= 0.95, qPrintable(QString::number(iou(core::kPepper))));
    QCOMPARE(iou(core::kPeduncle), 0.0);

    // J labels exactly what core's pickStalk gives for the hovered point and the labels now:
    // most of the peduncle, none of the labelled fruit and almost none of the main stem, whose
    // hue here is the stalk's (the stalk's last millimetres, on the stem's surface, stay).
    const QPoint stalkAt = visibleOf(core::kPeduncle);
    QVERIFY(stalkAt.x() >= 0);
    test::moveMouse(window.view(), stalkAt);
    const core::LabeledCloud withFruit = window.document()->cloud();
    const auto expected = core::pickStalk(withFruit, uint32_t(window.view()->pointAt(stalkAt)));
    window.findChild<QAction*>("actionAssistStalk")->trigger();
    QTRY_VERIFY_WITH_TIMEOUT(!assist->isBusy(), 30000);
    std::vector<uint32_t> changed;
    std::size_t peduncleTaken = 0, peduncleAll = 0, otherTaken = 0;
    for (uint32_t i = 0; i < truth.size(); ++i) {
      const uint32_t now = window.document()->cloud().labels()[i];
      if (now != withFruit.labels()[i]) {
        changed.push_back(i);
        QCOMPARE(now, core::kPeduncle);
        QVERIFY(withFruit.labels()[i] != core::kPepper);
      }
      peduncleAll += truth[i] == core::kPeduncle;
      peduncleTaken += truth[i] == core::kPeduncle && now == core::kPeduncle;
      otherTaken += truth[i] == core::kOtherPlant && now == core::kPeduncle;
    }
    QVERIFY(changed == expected);
    QVERIFY2(peduncleTaken >= 0.75 * double(peduncleAll),
             qPrintable(QString("%1 of %2").arg(peduncleTaken).arg(peduncleAll)));
    QVERIFY2(otherTaken <= peduncleTaken / 20,
             qPrintable(QString("%1 other-plant points").arg(otherTaken)));
    QVERIFY(iou(core::kPepper) >= 0.95);

    // Each click is one undo step.
    window.findChild<QAction*>("actionUndo")->trigger();
    QVERIFY(window.document()->cloud().labels() == withFruit.labels());
    QVERIFY(iou(core::kPepper) >= 0.95);
  }

  void anUnlabelledSceneIsProposedItsFruitsByTheirShape() {
    // The first cloud of a session, nothing labelled anywhere: no model can be trained, and the
    // proposal is the fruits found by their shape, their stalks, and the rest other plant.
    const auto spec = core::scenesPreset();
    const std::string& id = spec.splits.at("50-50").test.front();
    const auto it = std::find_if(spec.clouds.begin(), spec.clouds.end(),
                                 [&](const core::SynthCloudSpec& c) { return c.id == id; });
    QVERIFY(it != spec.clouds.end());
    core::CloudTruth cuts;
    core::LabeledCloud cloud = core::generateCloud(it->params, &cuts);
    const std::vector<uint32_t> truth = cloud.labels();
    std::fill(cloud.labels().begin(), cloud.labels().end(), core::kUnlabelled);
    test::TempDir dir;
    ui::MainWindow window;
    QVERIFY(openWritten(window, dir, "scene.ply", cloud));
    auto* assist = window.assist();
    window.findChild<QAction*>("actionAssistPropose")->setChecked(true);
    QTRY_VERIFY_WITH_TIMEOUT(assist->proposedPoints() > 0 && assist->isIdle(), 120000);
    QVERIFY2(assist->summary().contains("found by their shape"), qPrintable(assist->summary()));
    QCOMPARE(assist->proposedPoints(), cloud.size());
    QCOMPARE(assist->acceptAll(), cloud.size());
    const auto& labels = window.document()->cloud().labels();
    std::size_t both = 0, either = 0;
    for (std::size_t i = 0; i < labels.size(); ++i) {
      both += labels[i] == core::kPepper && truth[i] == core::kPepper;
      either += labels[i] == core::kPepper || truth[i] == core::kPepper;
    }
    const double iou = double(both) / double(std::max<std::size_t>(1, either));
    QVERIFY2(iou >= 0.6, qPrintable(QString("pepper IoU %1 of %2 peppers: %3")
                                        .arg(iou)
                                        .arg(cuts.peppers.size())
                                        .arg(assist->summary())));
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
    // Every point unlabelled, every point proposed; the fruit and the rest mostly right, the
    // fruit shaped by the one-click tools (and not the green neighbouring fruit the model
    // proposes pepper in part).
    QVERIFY2(assist->summary().contains("1 fruit(s) shaped"), qPrintable(assist->summary()));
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
    QVERIFY2(pepperRight > pepper * 9 / 10,
             qPrintable(QString("%1 of %2").arg(pepperRight).arg(pepper)));
    QVERIFY2(otherRight > other * 9 / 10,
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
