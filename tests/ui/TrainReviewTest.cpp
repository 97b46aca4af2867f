// GUI tests of train and review inside the app, on the bundled sample dataset: training from
// the panel, the chart and the counts against core, the false-positive browser against core's
// clustering, cancelling a training, and live mode.

#include <QCheckBox>
#include <QComboBox>
#include <QDir>
#include <QDockWidget>
#include <QMessageBox>
#include <QPushButton>
#include <QSignalSpy>
#include <QSlider>
#include <QSpinBox>
#include <QStandardPaths>
#include <QSurfaceFormat>
#include <QtTest/QtTest>
#include <filesystem>

#include "TestSupport.h"
#include "UiTestSupport.h"
#include "peduncle/core/cloud/LabelSchema.h"
#include "peduncle/core/detector/Detector.h"
#include "peduncle/core/eval/Review.h"
#include "peduncle/core/io/CloudIO.h"
#include "peduncle/core/io/Dataset.h"
#include "peduncle/ui/CloudView.h"
#include "peduncle/ui/DetectorController.h"
#include "peduncle/ui/LabelDocument.h"
#include "peduncle/ui/MainWindow.h"
#include "peduncle/ui/PrChartView.h"
#include "peduncle/ui/ReviewPanel.h"
#include "peduncle/ui/TrainPanel.h"
#include "peduncle/ui/TuneHeatMap.h"
#include "peduncle/ui/TuningPanel.h"

using namespace peduncle;

namespace {

/// A copy of datasets/sample in a temporary folder (the tests must not touch the repository).
std::string copySample(const test::TempDir& dir) {
  for (const auto& e : std::filesystem::directory_iterator(PEDUNCLE_SAMPLE_DIR))
    std::filesystem::copy_file(e.path(), dir.file(e.path().filename().string()));
  return dir.file("manifest.json");
}

struct Session {
  ui::MainWindow window;
  QSignalSpy loaded{&window, &ui::MainWindow::cloudLoaded};
  QSignalSpy trained{window.detector(), &ui::DetectorController::trained};
  QSignalSpy failed{window.detector(), &ui::DetectorController::trainingFailed};
  QSignalSpy cancelled{window.detector(), &ui::DetectorController::trainingCancelled};
  QSignalSpy evaluated{&window, &ui::MainWindow::evaluationShown};
  QSignalSpy scored{&window, &ui::MainWindow::cloudScored};

  bool open(const std::string& manifest) {
    window.resize(1400, 900);
    window.show();
    if (!QTest::qWaitForWindowExposed(&window))
      return false;
    window.openDataset(QString::fromStdString(manifest));
    return loaded.count() > 0 || loaded.wait(60000);
  }
  /// The paper's configuration with a small training cap, so a training takes seconds.
  void quickConfig() {
    window.trainPanel()->setPreset("paper");
    auto* cap = window.trainPanel()->findChild<QSpinBox*>("trainMaxSamples");
    cap->setValue(1500);
  }
  void click(const char* name) {
    auto* b = window.findChild<QPushButton*>(name);
    QVERIFY2(b, name);
    QTest::mouseClick(b, Qt::LeftButton);
  }
  bool trainOnSplit() {
    quickConfig();
    window.trainPanel()->setSource(ui::TrainPanel::Source::DatasetSplit);
    const int before = trained.count();
    click("trainButton");
    return trained.count() > before || trained.wait(180000);
  }
};

std::vector<core::EvaluationInput> testClouds(const std::string& manifest) {
  const auto d = core::loadManifest(manifest).value();
  std::vector<core::EvaluationInput> out;
  auto test = d.subset("50-50", "test");
  if (!test.ok())
    return out;
  for (const core::DatasetCloud* c : test.value())
    out.push_back({c->resolvedPath, c->colour});
  return out;
}

}  // namespace

class TrainReviewTest : public QObject {
  Q_OBJECT
 private slots:
  void initTestCase() { QStandardPaths::setTestModeEnabled(true); }
  void init() { test::resetAppState(); }

  void trainFromThePanelAndTheChartAgreesWithCore() {
    test::TempDir dir;
    const std::string manifest = copySample(dir);
    Session s;
    QVERIFY(s.open(manifest));
    QVERIFY(s.trainOnSplit());
    const QString result = s.window.trainPanel()->resultText();
    QVERIFY2(result.contains("support vectors") && result.contains("validation AUC"),
             qPrintable(result));
    QVERIFY(s.window.detector()->model());

    // Review on the split's test clouds, per colour.
    auto* review = s.window.reviewPanel();
    review->setEvaluationSet(ui::ReviewPanel::EvaluationSet::DatasetTest);
    review->findChild<QComboBox*>("reviewGroup")->setCurrentText("colour");
    const int before = s.evaluated.count();
    s.click("reviewEvaluate");
    QVERIFY(s.evaluated.count() > before || s.evaluated.wait(120000));
    QTRY_VERIFY_WITH_TIMEOUT(review->evaluation() && !review->evaluation()->groups.empty(), 60000);
    auto core = core::evaluateModel(*s.window.detector()->model(), testClouds(manifest),
                                    s.window.detector()->model()->preprocess);
    QVERIFY(core.ok());
    QCOMPARE(review->evaluation()->overall.curve.aucPr, core.value().overall.curve.aucPr);
    QCOMPARE(review->evaluation()->overall.points, core.value().overall.points);
    const QStringList legend = review->chart()->legendTexts();
    QVERIFY2(legend.value(0).contains(QString::number(core.value().overall.curve.aucPr, 'f', 3)),
             qPrintable(legend.join(" | ")));
    QCOMPARE(legend.size(), int(1 + core.value().groups.size()));

    // Moving the slider changes the counts exactly as core computes them.
    auto* slider = review->findChild<QSlider*>("thresholdSlider");
    for (int v : {100, 400, 700}) {
      slider->setValue(v);
      const core::Confusion expected = core::confusionAt(
          core.value().scores.scores, core.value().scores.positive, review->threshold());
      const core::Confusion shown = review->counts();
      QCOMPARE(shown.tp, expected.tp);
      QCOMPARE(shown.fp, expected.fp);
      QCOMPARE(shown.fn, expected.fn);
      QCOMPARE(shown.tn, expected.tn);
      QVERIFY(review->countsText().contains(QString("FP %1 ").arg(expected.fp)));
    }
    // A click on the curve sets the threshold of the curve point under the mouse (several
    // thresholds can share a pixel: any of them is right).
    s.window.findChild<QDockWidget*>("reviewDock")->raise();
    QTRY_VERIFY(review->chart()->isVisible());
    QTest::qWait(50);
    const auto& thresholds = core.value().overall.curve.thresholds;
    const double t = thresholds[thresholds.size() / 2];
    const QPoint at = review->chart()->positionOfThreshold(t);
    const double previous = review->threshold();
    // Through the window system, as a real click arrives (the chart's viewport gets it).
    QWidget* top = review->chart()->window();
    QTest::mouseClick(top->windowHandle(), Qt::LeftButton, {}, review->chart()->mapTo(top, at));
    QVERIFY(review->threshold() != previous);
    QVERIFY(std::find(thresholds.begin(), thresholds.end(), review->threshold()) !=
            thresholds.end());
    const QPoint picked = review->chart()->positionOfThreshold(review->threshold());
    QVERIFY2((picked - at).manhattanLength() <= 4, qPrintable(QString("clicked %1,%2 picked %3,%4")
                                                                  .arg(at.x())
                                                                  .arg(at.y())
                                                                  .arg(picked.x())
                                                                  .arg(picked.y())));
  }

  void modelFileRoundTripScoresAtStartAndExports() {
    test::TempDir dir;
    const std::string manifest = copySample(dir);
    const QString modelPath = QString::fromStdString(dir.file("sample.pedmodel"));
    {
      Session s;
      QVERIFY(s.open(manifest));
      QVERIFY(s.trainOnSplit());
      QString error;
      QVERIFY2(s.window.detector()->saveModel(modelPath, &error), qPrintable(error));
    }
    // What `peduncle-studio --model M CLOUD` does: the model before the cloud has loaded.
    Session s;
    s.window.resize(1400, 900);
    s.window.show();
    QVERIFY(QTest::qWaitForWindowExposed(&s.window));
    QVERIFY(s.window.openModel(modelPath));
    auto model = core::Model::load(modelPath.toStdString());
    QVERIFY(model.ok());
    QCOMPARE(s.window.detector()->model()->supportVectors(), model.value().supportVectors());
    const QString cloud = QString::fromStdString(dir.file("sample_02_red.ply"));
    s.window.openFile(cloud);
    QVERIFY(s.scored.count() > 0 || s.scored.wait(60000));
    QVERIFY(s.window.view()->hasScores());
    // The exports: the scored cloud as `predict` writes it, the PR CSV, the chart.
    const QString scored = QString::fromStdString(dir.file("scored.ply"));
    QVERIFY(s.window.exportScoredCloud(scored));
    auto written = core::readCloud(scored.toStdString());
    QVERIFY(written.ok());
    QVERIFY(written.value().cloud.hasScores());
    QCOMPARE(written.value().cloud.size(), s.window.document()->cloud().size());
    QVERIFY(s.window.exportPrCsv(QString::fromStdString(dir.file("pr.csv"))));
    QVERIFY(test::readBytes(dir.file("pr.csv")).find("threshold,precision,recall") == 0);
    QVERIFY(s.window.exportChartPng(QString::fromStdString(dir.file("pr.png"))));
    QCOMPARE(QImage(QString::fromStdString(dir.file("pr.png"))).size(), QSize(1000, 750));
    // A wrong model file is refused with a dialog naming it; the loaded model stays.
    const std::string bad = dir.file("bad.pedmodel");
    test::writeBytes(bad, "not a model");
    const auto kept = s.window.detector()->model();
    QVERIFY(!s.window.openModel(QString::fromStdString(bad)));
    QCOMPARE(s.window.detector()->model(), kept);
    auto* box = s.window.findChild<QMessageBox*>("errorDialog");
    QVERIFY(box && box->text().contains("bad.pedmodel"));
  }

  void theBrowsersClustersAreCoresAndRelabelIsOneUndo() {
    test::TempDir dir;
    const std::string manifest = copySample(dir);
    Session s;
    QVERIFY(s.open(manifest));
    QVERIFY(s.trainOnSplit());
    QVERIFY(s.scored.count() > 0 || s.scored.wait(60000));
    auto* review = s.window.reviewPanel();
    // A low threshold makes false positives to browse.
    review->setThreshold(-0.5);
    const auto& cloud = s.window.document()->cloud();
    auto scoredCore = core::scoreCloud(*s.window.detector()->model(), cloud, "open");
    QVERIFY(scoredCore.ok());
    auto outcomes = core::outcomesAt(cloud, scoredCore.value().sourceScores, review->threshold());
    for (std::size_t i = 0; i < outcomes.size(); ++i)
      if (!std::isfinite(scoredCore.value().sourceScores[i]))
        outcomes[i] = core::Outcome::Unlabelled;
    const auto expected =
        core::clusterOutcomes(cloud, scoredCore.value().sourceScores, outcomes,
                              core::Outcome::FalsePositive, review->clusterParams());
    QCOMPARE(review->clusters().size(), expected.size());
    QVERIFY2(!expected.empty(), "no false-positive clusters at this threshold");
    for (std::size_t k = 0; k < expected.size(); ++k)
      QVERIFY(review->clusters()[k].indices == expected[k].indices);
    // Select, fly there, relabel as peduncle in one undoable step.
    const Eigen::Vector3d before = s.window.view()->cameraPosition();
    review->selectCluster(0);
    QVERIFY((s.window.view()->cameraPosition() - before).norm() > 1e-6);
    const std::vector<uint32_t> labels = cloud.labels();
    s.click("relabelCluster");
    for (uint32_t i : expected[0].indices)
      QCOMPARE(s.window.document()->cloud().labels()[i], uint32_t(core::kPeduncle));
    QVERIFY(s.window.document()->undo());
    QVERIFY(s.window.document()->cloud().labels() == labels);
  }

  void cancelKeepsThePreviousModelAndTheWindowResponsive() {
    test::TempDir dir;
    const std::string manifest = copySample(dir);
    Session s;
    QVERIFY(s.open(manifest));
    QVERIFY(s.trainOnSplit());
    const auto previous = s.window.detector()->model();
    // A slow training (every point of the session, PFH-125) cancelled right away.
    s.window.trainPanel()->setPreset("best");
    s.window.trainPanel()->setSource(ui::TrainPanel::Source::SessionClouds);
    s.click("trainButton");
    QVERIFY(s.window.detector()->isTraining());
    QTest::qWait(200);
    const int failures = s.failed.count();
    const int cancels = s.cancelled.count();
    s.click("trainCancel");
    QVERIFY(s.cancelled.count() > cancels);
    QCOMPARE(s.failed.count(), failures);  // a cancel is not a failure
    QVERIFY(!s.window.detector()->isTraining());
    QVERIFY(s.window.trainPanel()->resultText().contains("cancelled"));
    // Responsive: events are processed while the cancelled worker winds down.
    QElapsedTimer timer;
    timer.start();
    QTest::qWait(100);
    QVERIFY(timer.elapsed() < 2000);
    s.window.detector()->waitForJobs();
    QCOMPARE(s.window.detector()->model(), previous);
  }

  void aTuningCellClickTrainsThatSettingAndScoresTheOpenCloud() {
    test::TempDir dir;
    const std::string manifest = copySample(dir);
    Session s;
    QVERIFY(s.open(manifest));
    s.quickConfig();
    auto* tuning = s.window.tuningPanel();
    QCOMPARE(tuning->dataset(), QFileInfo(QString::fromStdString(manifest)).absoluteFilePath());
    tuning->setCacheDirectory(QString::fromStdString(dir.file("cache")));
    tuning->setKernels({core::Kernel::Rbf});
    tuning->setGrid({0.001, 0.01}, {1, 10});
    tuning->setFolds(2);
    tuning->setMaxSamples(800);
    QSignalSpy finished(tuning, &ui::TuningPanel::finished);
    tuning->start();
    QVERIFY(finished.wait(300000));
    QCOMPARE(finished.last().at(0).toBool(), false);
    s.window.findChild<QDockWidget*>("tuneDock")->raise();
    ui::TuneHeatMap* map = tuning->heatMap(core::Kernel::Rbf);
    QVERIFY(map);
    QTRY_VERIFY(map->isVisible());
    // Click the cell gamma 0.01 (row 1 of the sorted axis or 0: find it), C 1.
    int row = -1, col = -1;
    for (int g = 0; g < map->gammaCount(); ++g)
      if (std::abs(map->gamma(g) - 0.01) < 1e-12)
        row = g;
    for (int c = 0; c < map->cCount(); ++c)
      if (std::abs(map->C(c) - 1.0) < 1e-12)
        col = c;
    QVERIFY(row >= 0 && col >= 0 && map->isFinished(row, col));
    const int trainedBefore = s.trained.count();
    const int scoredBefore = s.scored.count();
    QTest::mouseClick(map, Qt::LeftButton, {}, map->cellRect(row, col).center());
    QVERIFY(s.trained.count() > trainedBefore || s.trained.wait(180000));
    const auto model = s.window.detector()->model();
    QVERIFY(model);
    QCOMPARE(model->params.kernel, core::Kernel::Rbf);
    QCOMPARE(model->params.gamma, 0.01);
    QCOMPARE(model->params.C, 1.0);
    QVERIFY(s.scored.count() > scoredBefore || s.scored.wait(60000));
    QVERIFY(s.window.view()->hasScores());
  }

  void liveModeScoresAfterAStroke() {
    test::TempDir dir;
    const std::string manifest = copySample(dir);
    Session s;
    QVERIFY(s.open(manifest));
    QSignalSpy live(&s.window, &ui::MainWindow::liveScored);
    auto* box = s.window.trainPanel()->findChild<QCheckBox*>("liveMode");
    QVERIFY(box);
    box->setChecked(true);
    // The sample cloud is labelled: the first live result comes once the features are ready.
    QVERIFY(live.count() > 0 || live.wait(120000));
    QVERIFY(s.window.view()->hasScores());
    QCOMPARE(s.window.view()->colourMode(), ui::ColourMode::Score);
    // A stroke (eraser over the middle) retrains and re-scores.
    const int before = live.count();
    QApplication::setActiveWindow(&s.window);
    QTest::keyClick(s.window.view(), Qt::Key_B);
    QTest::keyClick(s.window.view(), Qt::Key_0);
    const QPoint c(s.window.view()->width() / 2, s.window.view()->height() / 2);
    test::stroke(s.window.view(), {c, c + QPoint(20, 0)});
    QVERIFY(live.count() > before || live.wait(60000));
    QVERIFY2(live.last().at(0).toString().contains("points"),
             qPrintable(live.last().at(0).toString()));
  }
};

int main(int argc, char** argv) {
  QSurfaceFormat::setDefaultFormat(peduncle::ui::CloudView::defaultSurfaceFormat());
  QApplication app(argc, argv);
  QApplication::setOrganizationName("PeduncleStudioTrainReviewTests");
  TrainReviewTest test;
  return QTest::qExec(&test, argc, argv);
}

#include "TrainReviewTest.moc"
