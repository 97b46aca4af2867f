// GUI tests of the cut-pose panel on toy peppers: the poses are drawn and the list and the view
// select together, a missing fruit source is a dialog, and an annotated cut is written to the
// truth file that core reads back.

#include <QAction>
#include <QMessageBox>
#include <QPushButton>
#include <QSignalSpy>
#include <QStandardPaths>
#include <QSurfaceFormat>
#include <QTableWidget>
#include <QtTest/QtTest>

#include "TestSupport.h"
#include "ToyPepper.h"
#include "UiTestSupport.h"
#include "peduncle/core/cloud/LabelSchema.h"
#include "peduncle/core/detector/Detector.h"
#include "peduncle/core/detector/NamedConfig.h"
#include "peduncle/core/features/PreparedCloud.h"
#include "peduncle/core/io/CloudIO.h"
#include "peduncle/core/io/TruthFile.h"
#include "peduncle/ui/CloudView.h"
#include "peduncle/ui/CutPoseController.h"
#include "peduncle/ui/CutPosePanel.h"
#include "peduncle/ui/DetectorController.h"
#include "peduncle/ui/MainWindow.h"

using namespace peduncle;

namespace {

/// Two toy peppers side by side (12 cm apart), each with its stalk up (-y).
core::LabeledCloud twoPeppers() {
  core::LabeledCloud cloud = test::toyPepper(3);
  const core::LabeledCloud other = test::toyPepper(4);
  for (std::size_t i = 0; i < other.size(); ++i)
    cloud.addPoint(other.positions()[i] + Eigen::Vector3f(0.12f, 0, 0), other.colours()[i],
                   other.labels()[i]);
  return cloud;
}

struct Session {
  ui::MainWindow window;
  QSignalSpy loaded{&window, &ui::MainWindow::cloudLoaded};
  QSignalSpy cuts{&window, &ui::MainWindow::cutsShown};

  bool open(const std::string& path) {
    if (!test::showWindow(window, {1400, 900}))
      return false;
    window.openFile(QString::fromStdString(path));
    return loaded.count() > 0 || loaded.wait(30000);
  }
  ui::CloudView* view() { return window.view(); }
};

}  // namespace

class CutPoseTest : public QObject {
  Q_OBJECT
 private slots:
  void initTestCase() {
    QStandardPaths::setTestModeEnabled(true);
    // A small peduncle detector trained on the toy scene (seconds).
    auto config = core::namedConfig("paper").value();
    config.train.maxSamples = 1500;
    auto prepared = core::prepareCloud(twoPeppers(), "toy", config.preprocess, config.features);
    QVERIFY(prepared.ok());
    auto model = core::trainDetector({&prepared.value()}, config);
    QVERIFY2(model.ok(), model.ok() ? "" : model.error().message().c_str());
    m_model = std::make_shared<const core::Model>(std::move(model).value());
  }
  void init() { test::resetAppState(); }

  void posesAreDrawnAndTheListFollowsTheSelection() {
    test::TempDir dir;
    const std::string path = dir.file("two.ply");
    QVERIFY(core::writeCloud(path, twoPeppers()).ok());
    Session s;
    QVERIFY(s.open(path));
    QCOMPARE(s.view()->poseActorCount(), 0);
    s.window.detector()->setModel(m_model);
    QTest::mouseClick(s.window.findChild<QPushButton*>("findCutsButton"), Qt::LeftButton);
    QVERIFY(s.cuts.count() > 0 || s.cuts.wait(30000));

    const auto cuts = s.window.cutPoses()->cuts();
    QVERIFY(cuts);
    const auto& peppers = cuts->peppers;
    QCOMPARE(peppers.size(), std::size_t(2));
    // Per ok pepper a disc, an arrow and the centreline; a marker for the others.
    int expected = 0, ok = 0;
    for (const auto& p : peppers) {
      ok += p.status == core::CutStatus::Ok;
      expected += p.status == core::CutStatus::Ok ? 2 + (p.centreline.size() >= 2) : 1;
    }
    QVERIFY2(ok >= 1, "no pepper of the toy scene got a cut");
    QCOMPARE(s.view()->poseActorCount(), expected);
    QCOMPARE(s.view()->truthActorCount(), 0);  // no truth file beside the cloud
    QCOMPARE(s.window.cutPosePanel()->rowCount(), 2);

    // List -> view: the second row selects that pepper and flies the camera to it.
    auto* list = s.window.findChild<QTableWidget*>("cutList");
    QVERIFY(list);
    const Eigen::Vector3d before = s.view()->cameraPosition();
    list->selectRow(1);
    const int second = peppers[1].id;
    QCOMPARE(s.view()->selectedPepper(), second);
    QVERIFY((s.view()->cameraPosition() - before).norm() > 1e-3);
    QVERIFY(!s.view()->highlight().empty());
    const QPoint centre = s.view()->projectPoint(peppers[1].fruitCentre);
    QVERIFY(std::abs(centre.x() - s.view()->width() / 2) < s.view()->width() / 8);

    // View -> list: a click on the other pepper's cut (or marker) selects its row.
    const auto& first = peppers[0];
    s.view()->setStandardView(ui::StandardView::Front);  // both peppers in the frame
    s.view()->renderNow();
    const QPoint at = s.view()->projectPoint(
        first.status == core::CutStatus::Ok ? first.cutPoint : first.fruitCentre);
    QVERIFY2(at.x() >= 0, qPrintable(QString("pepper %1 at %2 %3 %4, view %5x%6")
                                         .arg(first.id)
                                         .arg(first.cutPoint.x())
                                         .arg(first.cutPoint.y())
                                         .arg(first.cutPoint.z())
                                         .arg(s.view()->width())
                                         .arg(s.view()->height())));
    QTest::mouseClick(s.view(), Qt::LeftButton, {}, at);
    QCOMPARE(s.view()->selectedPepper(), first.id);
    QCOMPARE(s.window.cutPosePanel()->selectedPepper(), first.id);
  }

  void noFruitSourceIsADialog() {
    test::TempDir dir;
    core::LabeledCloud cloud = test::toyPepper(5);
    for (auto& l : cloud.labels())
      l = core::kUnlabelled;  // a real capture: nothing painted
    const std::string path = dir.file("bare.ply");
    QVERIFY(core::writeCloud(path, cloud).ok());
    Session s;
    QVERIFY(s.open(path));
    s.window.detector()->setModel(m_model);
    QVERIFY(!s.window.findCuts());
    QMessageBox* box = nullptr;
    QTRY_VERIFY((box = s.window.findChild<QMessageBox*>("errorDialog")) && box->isVisible());
    QVERIFY2(box->text().contains("no painted pepper points"), qPrintable(box->text()));
    QVERIFY(!s.window.cutPoses()->isRunning());
  }

  void annotatedCutIsSavedToTheTruthFile() {
    test::TempDir dir;
    const core::LabeledCloud cloud = test::toyPepper(6);
    const std::string path = dir.file("real.ply");
    QVERIFY(core::writeCloud(path, cloud).ok());
    Session s;
    QVERIFY(s.open(path));
    s.view()->renderNow();
    // Two visible stalk points, the lower (nearer the fruit) first.
    std::vector<std::pair<float, QPoint>> stalk;
    for (std::size_t i = 0; i < cloud.size(); ++i)
      if (cloud.labels()[i] == core::kPeduncle) {
        const QPoint q = s.view()->projectPoint(cloud.positions()[i]);
        if (q.x() >= 0)
          stalk.emplace_back(cloud.positions()[i].y(), q);
      }
    QVERIFY(stalk.size() > 20);
    std::sort(stalk.begin(), stalk.end(), [](auto& a, auto& b) { return a.first > b.first; });
    const QPoint lowPos = stalk[stalk.size() / 5].second,
                 highPos = stalk[stalk.size() * 4 / 5].second;
    const int64_t low = s.view()->pointAt(lowPos), high = s.view()->pointAt(highPos);
    QVERIFY(low >= 0 && high >= 0 && low != high);
    const Eigen::Vector3f a = cloud.positions()[static_cast<std::size_t>(low)];
    const Eigen::Vector3f b = cloud.positions()[static_cast<std::size_t>(high)];

    QTest::mouseClick(s.window.findChild<QPushButton*>("annotateCutButton"), Qt::LeftButton);
    QCOMPARE(s.view()->tool(), ui::Tool::AnnotateCut);
    auto* controller = s.window.cutPoses();
    QTest::mouseClick(s.view(), Qt::LeftButton, {}, lowPos);
    QVERIFY(s.view()->hasAnnotationMarker());
    QTest::mouseClick(s.view(), Qt::LeftButton, {}, highPos);
    QVERIFY(!s.view()->hasAnnotationMarker());
    QVERIFY(controller->isTruthDirty());
    QCOMPARE(s.view()->truthActorCount(), 1);  // the cut disc (a hand cut has no centreline)

    // Undo the placement, place it again, save with the Ctrl+S action.
    QTest::mouseClick(s.window.findChild<QPushButton*>("undoCutButton"), Qt::LeftButton);
    QVERIFY(!controller->hasTruth());
    QCOMPARE(s.view()->truthActorCount(), 0);
    QTest::mouseClick(s.view(), Qt::LeftButton, {}, lowPos);
    QTest::mouseClick(s.view(), Qt::LeftButton, {}, highPos);
    // Ctrl+Z (Edit > Undo) while annotating: first a pending first click, then the placement.
    auto* undo = s.window.findChild<QAction*>("actionUndo");
    QCOMPARE(undo->shortcut(), QKeySequence(QKeySequence::Undo));
    QVERIFY(undo->isEnabled());
    QVERIFY2(undo->text().contains("cut placement"), qPrintable(undo->text()));
    QTest::mouseClick(s.view(), Qt::LeftButton, {}, lowPos);
    QVERIFY(s.view()->hasAnnotationMarker());
    undo->trigger();
    QVERIFY(!s.view()->hasAnnotationMarker());
    QVERIFY(controller->hasTruth());
    undo->trigger();
    QVERIFY(!controller->hasTruth());
    QVERIFY(!undo->isEnabled());
    QTest::mouseClick(s.view(), Qt::LeftButton, {}, lowPos);
    QTest::mouseClick(s.view(), Qt::LeftButton, {}, highPos);
    QVERIFY(controller->hasTruth());
    s.window.findChild<QAction*>("actionSave")->trigger();
    QVERIFY(!controller->isTruthDirty());

    auto truth = core::readTruth(core::truthPathFor(path));
    QVERIFY2(truth.ok(), truth.ok() ? "" : truth.error().message().c_str());
    QCOMPARE(truth.value().peppers.size(), std::size_t(1));
    const auto& p = truth.value().peppers.front();
    QVERIFY((p.cutPoint - a).norm() < 1e-5f);
    QVERIFY(p.cutAxis.dot((b - a).normalized()) > 0.9999f);
    QVERIFY(p.cutAxis.y() < 0);  // up the stalk, away from the fruit
  }

  void draggingATruthDiscMovesTheCutAlongItsCentreline() {
    // A truth file with a bent centreline along the toy stalk: lowest stalk point -> middle ->
    // highest, its cut placed at the cut distance along it.
    test::TempDir dir;
    const core::LabeledCloud cloud = test::toyPepper(6);
    const std::string path = dir.file("traced.ply");
    QVERIFY(core::writeCloud(path, cloud).ok());
    std::vector<Eigen::Vector3f> stalk;
    for (std::size_t i = 0; i < cloud.size(); ++i)
      if (cloud.labels()[i] == core::kPeduncle)
        stalk.push_back(cloud.positions()[i]);
    QVERIFY(stalk.size() > 20);
    std::sort(stalk.begin(), stalk.end(), [](auto& a, auto& b) { return a.y() > b.y(); });
    const Eigen::Vector3f low = stalk.front(), mid = stalk[stalk.size() / 2], high = stalk.back();
    QVERIFY((high - mid).normalized().dot((mid - low).normalized()) < 0.9999f);
    core::CloudTruth truth;
    core::PepperTruth pepper;
    pepper.id = 1;
    pepper.fruitRadius = 0.03f;
    pepper.fruitCentre = low + Eigen::Vector3f(0, 0.03f, 0);
    pepper.stalkRadius = 0.003f;
    pepper.centreline = {low, mid, high};
    truth.peppers.push_back(pepper);
    core::placeTruthCuts(truth, truth.cutDistance);
    QVERIFY(core::writeTruth(core::truthPathFor(path), truth).ok());
    const auto reread = core::readTruth(core::truthPathFor(path));
    QVERIFY2(reread.ok(), reread.ok() ? "" : reread.error().message().c_str());

    Session s;
    QVERIFY(s.open(path));
    s.view()->renderNow();
    auto* controller = s.window.cutPoses();
    QVERIFY(controller->hasTruth());
    const auto placed = controller->placedTruth();
    QVERIFY(placed && placed->peppers.size() == 1);
    const Eigen::Vector3f drawn = placed->peppers.front().cutPoint;
    const QPoint from = s.view()->projectPoint(drawn);
    QVERIFY(from.x() >= 0);
    QCOMPARE(s.view()->truthCutAt(from), 1);
    QCOMPARE(s.view()->truthCutAt(from + QPoint(200, 200)), 0);
    // The target: a visible stalk point well up the second segment.
    QPoint to(-1, -1);
    int64_t target = -1;
    for (std::size_t k = stalk.size() * 7 / 10; k < stalk.size() && target < 0; ++k) {
      const QPoint q = s.view()->projectPoint(stalk[k]);
      const int64_t at = q.x() >= 0 ? s.view()->pointAt(q) : -1;
      if (at >= 0 && (cloud.positions()[static_cast<std::size_t>(at)] - drawn).norm() > 0.008f) {
        to = q;
        target = at;
      }
    }
    QVERIFY(target >= 0);
    const Eigen::Vector3f landing = cloud.positions()[static_cast<std::size_t>(target)];

    QTest::mouseClick(s.window.findChild<QPushButton*>("annotateCutButton"), Qt::LeftButton);
    QCOMPARE(s.view()->tool(), ui::Tool::AnnotateCut);
    QSignalSpy dragged(s.view(), &ui::CloudView::truthCutDragged);
    std::vector<QPoint> path3{from};
    for (int k = 1; k <= 6; ++k)
      path3.push_back(from + (to - from) * k / 6);
    test::stroke(s.view(), path3);
    QCOMPARE(dragged.count(), 1);
    QVERIFY(!s.view()->hasAnnotationMarker());  // a drag is not a first click
    QVERIFY(controller->isTruthDirty());
    const auto& moved = controller->truth()->peppers.front();
    QVERIFY2((moved.cutPoint - landing).norm() < 1e-6f,
             qPrintable(QString::number((moved.cutPoint - landing).norm())));
    // The axis along the centreline's segment where it landed; by hand now (no centreline).
    QVERIFY(moved.cutAxis.dot((high - mid).normalized()) > 0.9999f);
    QVERIFY(moved.centreline.empty());
    QCOMPARE(s.view()->truthCutAt(s.view()->projectPoint(landing)), 1);

    // Ctrl+Z puts it back where the centreline placed it; the file is not touched until saved.
    auto* undo = s.window.findChild<QAction*>("actionUndo");
    QVERIFY(undo->isEnabled());
    undo->trigger();
    QVERIFY(!controller->isTruthDirty());
    QVERIFY((controller->placedTruth()->peppers.front().cutPoint - drawn).norm() < 1e-6f);
    QCOMPARE(controller->truth()->peppers.front().centreline.size(), std::size_t(3));
    // A click on the disc without moving it is a first click of a placement, not a move.
    QTest::mouseClick(s.view(), Qt::LeftButton, {}, from);
    QVERIFY(s.view()->hasAnnotationMarker());
    QCOMPARE(dragged.count(), 1);
    undo->trigger();
    QVERIFY(!s.view()->hasAnnotationMarker());

    // Dragged again and saved: the file holds the moved cut.
    test::stroke(s.view(), path3);
    s.window.findChild<QAction*>("actionSave")->trigger();
    QVERIFY(!controller->isTruthDirty());
    auto saved = core::readTruth(core::truthPathFor(path));
    QVERIFY(saved.ok());
    QVERIFY((saved.value().peppers.front().cutPoint - landing).norm() < 1e-6f);
  }

 private:
  std::shared_ptr<const core::Model> m_model;
};

int main(int argc, char** argv) {
  QSurfaceFormat::setDefaultFormat(peduncle::ui::CloudView::defaultSurfaceFormat());
  QApplication app(argc, argv);
  QApplication::setOrganizationName("PeduncleStudioCutPoseTests");
  CutPoseTest test;
  return QTest::qExec(&test, argc, argv);
}

#include "CutPoseTest.moc"
