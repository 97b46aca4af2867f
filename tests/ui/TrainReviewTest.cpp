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
#include <QToolButton>
#include <QTreeWidget>
#include <QtTest/QtTest>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "TestSupport.h"
#include "UiTestSupport.h"
#include "peduncle/core/cloud/LabelSchema.h"
#include "peduncle/core/detector/Detector.h"
#include "peduncle/core/eval/Review.h"
#include "peduncle/core/io/CloudIO.h"
#include "peduncle/core/io/Dataset.h"
#include "peduncle/ui/CloudListPanel.h"
#include "peduncle/ui/CloudView.h"
#include "peduncle/ui/DetectorController.h"
#include "peduncle/ui/LabelDocument.h"
#include "peduncle/ui/LabelPanel.h"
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

/// The sample dataset with a five-class schema of its own: pepper 1 -> fruit 11, peduncle 2 ->
/// stem-like "peduncle" 12, other 3 -> leaf 13 / stem 14 / background 15 by point index; target
/// peduncle, background ignored. The first cloud also holds 7 points of id 9, which the schema
/// does not declare.
std::string fiveClassSample(const test::TempDir& dir) {
  const std::string paper = copySample(dir);
  auto j = nlohmann::json::parse(test::readBytes(paper));
  bool first = true;
  for (auto& c : j["clouds"]) {
    const std::string path = dir.file(c["path"].get<std::string>());
    auto cloud = core::readCloud(path).value().cloud;
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      uint32_t& l = cloud.labels()[i];
      l = l == 1 ? 11 : l == 2 ? 12 : l == 3 ? (i % 5 == 0 ? 15 : (i % 2 ? 13 : 14)) : l;
    }
    if (first)
      for (std::size_t i = 0; i < 7; ++i)
        cloud.labels()[i * 11] = 9;
    first = false;
    EXPECT_TRUE(core::writeCloud(path, cloud).ok());
    c.erase("truth");
  }
  j["labels"] = nlohmann::json::parse(R"([
    {"id": 11, "name": "fruit", "colour": [230, 40, 40], "key": "1", "role": "fruit"},
    {"id": 12, "name": "peduncle", "colour": [255, 215, 0], "key": "2"},
    {"id": 13, "name": "leaf", "colour": [60, 180, 75], "key": "3"},
    {"id": 14, "name": "stem", "colour": [170, 110, 40], "key": "4"},
    {"id": 15, "name": "background", "colour": [90, 90, 90], "key": "5"}])");
  j["target"] = "peduncle";
  j["ignore"] = {"background"};
  const std::string manifest = dir.file("five.json");
  test::writeBytes(manifest, j.dump(2));
  return manifest;
}

std::map<uint32_t, std::size_t> countsOf(const std::vector<uint32_t>& labels) {
  std::map<uint32_t, std::size_t> n;
  for (uint32_t l : labels)
    ++n[l];
  return n;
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
    QVERIFY2(result.contains("support vectors") && result.startsWith("Validation AUC"),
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

  void aFiveClassDatasetShowsItsClassesPaintsWithItsKeysAndIsReviewedOnItsTarget() {
    test::TempDir dir;
    const std::string manifest = fiveClassSample(dir);
    Session s;
    QVERIFY(s.open(manifest));
    const QString path = s.window.currentPath();
    QVERIFY(path.endsWith("sample_01_red.ply"));
    const auto& schema = s.window.schema();
    // The classes panel: the dataset's classes with their keys, and id 9 by its number.
    for (const char* name : {"unlabelled", "fruit", "peduncle", "leaf", "stem", "background", "9"})
      QVERIFY2(s.window.labelPanel()->findChild<QToolButton*>(QString("paint_") + name), name);
    QVERIFY(!s.window.labelPanel()->findChild<QToolButton*>("paint_pepper"));
    QVERIFY(s.window.labelPanel()->findChild<QToolButton*>("paint_leaf")->text().startsWith("3"));
    QVERIFY(schema.find(9) && !schema.find(9)->declared);
    // The counts in the panel and in the Clouds list, per id; 9 on its own, never merged.
    auto counts = countsOf(s.window.document()->cloud().labels());
    QCOMPARE(counts[9], std::size_t(7));
    for (uint32_t id : {11u, 12u, 13u, 14u, 15u, 9u})
      QCOMPARE(s.window.labelPanel()->countText(id), QString::number(counts[id]));
    s.window.cloudList()->waitForCounts();
    QCOMPARE(s.window.cloudList()->countText(path, 13), QString::number(counts[13]));
    QCOMPARE(s.window.cloudList()->countText(path, 9), QString("9: 7"));
    QStringList headers;
    for (int c = 0; c < s.window.cloudList()->tree()->columnCount(); ++c)
      headers << s.window.cloudList()->tree()->headerItem()->text(c);
    QVERIFY2(headers.join(",").endsWith("Fruit,Peduncle,Leaf,Stem,Background,Other ids"),
             qPrintable(headers.join(",")));

    // Paint with the schema's key 3 (leaf): a brush stroke across the middle of the view.
    QApplication::setActiveWindow(&s.window);
    QTRY_VERIFY(s.window.isActiveWindow());
    s.window.view()->setFocus();
    QTest::keyClick(s.window.view(), Qt::Key_3);
    QCOMPARE(s.window.labelPanel()->currentClass(), 13u);
    QTest::keyClick(s.window.view(), Qt::Key_B);
    const QPoint c(s.window.view()->width() / 2, s.window.view()->height() / 2);
    test::stroke(s.window.view(), {c - QPoint(60, 0), c, c + QPoint(60, 0)});
    const auto painted = countsOf(s.window.document()->cloud().labels());
    QVERIFY2(painted.at(13) > counts[13],
             qPrintable(QString("leaf %1 -> %2").arg(counts[13]).arg(painted.at(13))));
    QCOMPARE(s.window.labelPanel()->countText(13), QString::number(painted.at(13)));
    // Saved into the file itself (ids 9 and 11..15 fit its uint label field).
    QVERIFY(s.window.saveLabels());
    core::ReadOptions any;
    any.validateLabels = false;
    auto reread = core::readCloud(path.toStdString(), any);
    QVERIFY(reread.ok());
    QVERIFY(reread.value().cloud.labels() == s.window.document()->cloud().labels());
    QVERIFY(!QFileInfo::exists(path + ".labels"));

    // Train on the split: the model learns the dataset's target against its classes.
    QVERIFY(s.trainOnSplit());
    QVERIFY(s.scored.count() > 0 || s.scored.wait(60000));
    const auto model = s.window.detector()->model();
    QCOMPARE(model->positiveLabel, 12u);
    QCOMPARE(model->className(13), std::string("leaf"));
    const core::ClassRoles roles = model->roles();
    QVERIFY(roles.roleOf(15) == 0 && roles.roleOf(13) == -1 && roles.roleOf(11) == -1);
    // The review counts the open cloud with those roles: core's outcomes exactly; ignored
    // background and the undeclared 9 are left out, leaf and stem are negatives.
    auto* review = s.window.reviewPanel();
    QCOMPARE(review->roles().target, 12u);
    review->setThreshold(-0.5);
    const auto& cloud = s.window.document()->cloud();
    const auto& scores = review->openScores();
    auto expected = core::outcomesAt(cloud, scores, review->threshold(), roles);
    for (std::size_t i = 0; i < expected.size(); ++i)
      if (!std::isfinite(scores[i]))
        expected[i] = core::Outcome::Unlabelled;
    QVERIFY(review->outcomes() == expected);
    std::size_t negatives = 0;
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const uint32_t l = cloud.labels()[i];
      if (l == 15 || l == 9)
        QCOMPARE(review->outcomes()[i], core::Outcome::Unlabelled);
      if ((l == 13 || l == 14) && std::isfinite(scores[i])) {
        QVERIFY(review->outcomes()[i] == core::Outcome::TrueNegative ||
                review->outcomes()[i] == core::Outcome::FalsePositive);
        ++negatives;
      }
    }
    QVERIFY(negatives > 0);
    QVERIFY2(review->countsText().contains("positive: Peduncle"), qPrintable(review->countsText()));
    // Relabelling offers the dataset's classes; a false positive defaults to the target.
    const auto choices = review->relabelChoices();
    QVERIFY(std::find(choices.begin(), choices.end(), 13u) != choices.end());
    QVERIFY(std::find(choices.begin(), choices.end(), uint32_t(core::kOtherPlant)) ==
            choices.end());
    review->setBrowsedOutcome(core::Outcome::FalsePositive);
    QCOMPARE(review->relabelClass(), 12u);
    // The exported scored cloud predicts the target's id.
    const QString exported = QString::fromStdString(dir.file("scored.pcd"));
    QVERIFY(s.window.exportScoredCloud(exported));
    QVERIFY(test::readBytes(exported.toStdString()).find("predicted") != std::string::npos);
  }

  void paintedLabelsAreValidatedOnBlocksOrWholeClouds() {
    // Issue 12: validation on painted labels held out random points of the same cloud (near
    // copies of their neighbours). One cloud: spatial blocks; several: whole clouds.
    test::TempDir dir;
    const std::string manifest = copySample(dir);
    Session s;
    QVERIFY(s.open(manifest));
    s.quickConfig();
    for (const auto source :
         {ui::TrainPanel::Source::OpenCloud, ui::TrainPanel::Source::SessionClouds}) {
      s.window.trainPanel()->setSource(source);
      const int before = s.trained.count();
      s.click("trainButton");
      QVERIFY(s.trained.count() > before || s.trained.wait(180000));
      const QString result = s.window.trainPanel()->resultText();
      qInfo("%s", qPrintable(result));
      QVERIFY2(result.startsWith("Validation AUC"), qPrintable(result));
      QVERIFY2(result.contains(source == ui::TrainPanel::Source::OpenCloud ? "spatial blocks"
                                                                           : "whole clouds"),
               qPrintable(result));
    }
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
