// GUI tests of the tuning panel under a real (virtual) display: a small grid over a generated
// dataset fills the heat map cell by cell with core::runTune's numbers, the best cell is the
// highest, a mouse click on a cell asks for that setting, Cancel keeps the finished cells, and
// the CSV and PNG exports hold what the panel shows. Guards against the panel showing numbers
// other than core's (core run separately, with its own feature cache), a wrong best cell, and
// a lost cancel.

#include <QApplication>
#include <QDir>
#include <QElapsedTimer>
#include <QHelpEvent>
#include <QImage>
#include <QPushButton>
#include <QSignalSpy>
#include <QSpinBox>
#include <QStandardPaths>
#include <QSurfaceFormat>
#include <QToolTip>
#include <QtTest/QtTest>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>

#include "TestSupport.h"
#include "peduncle/core/eval/SweepPlan.h"
#include "peduncle/core/eval/Tune.h"
#include "peduncle/core/synth/SynthDataset.h"
#include "peduncle/ui/CloudView.h"
#include "peduncle/ui/TuneHeatMap.h"
#include "peduncle/ui/TuningPanel.h"

using namespace peduncle;

namespace {

std::size_t filesIn(const QString& folder) {
  return static_cast<std::size_t>(QDir(folder).entryList(QDir::Files).size());
}

QString screenshotPath(const QString& name) {
  const QString dir = qEnvironmentVariableIsSet("PEDUNCLE_SCREENSHOT_DIR")
                          ? qEnvironmentVariable("PEDUNCLE_SCREENSHOT_DIR")
                          : QDir::tempPath();
  return dir + "/" + name;
}

/// (gamma index, C index) of a cell in a heat map; (-1, -1) when it is not there.
QPoint indexOf(const ui::TuneHeatMap& map, const core::TuneCell& cell) {
  for (int g = 0; g < map.gammaCount(); ++g)
    for (int c = 0; c < map.cCount(); ++c)
      if (map.gamma(g) == cell.gamma && map.C(c) == cell.C)
        return QPoint(g, c);
  return QPoint(-1, -1);
}

}  // namespace

class TuningPanelTest : public QObject {
  Q_OBJECT

  std::unique_ptr<test::TempDir> m_dir;
  QString m_manifest, m_cache;

  /// 2 gammas x 2 Cs of RBF, 2 folds over the split's 3 training clouds, small fits.
  void smallGrid(ui::TuningPanel& panel) {
    panel.setDataset(m_manifest);
    QVERIFY(panel.setSplit("50-50"));
    panel.setCacheDirectory(m_cache);
    panel.setKernels({core::Kernel::Rbf});
    panel.setGrid({0.01, 0.1}, {1, 10});
    panel.setFolds(2);
    panel.setMaxSamples(800);
  }

 private slots:
  void initTestCase() {
    QStandardPaths::setTestModeEnabled(true);
    m_dir = std::make_unique<test::TempDir>();
    // Six small red clouds, split 50-50 (3 train, 3 test).
    auto spec = core::customPreset(6, 4242, core::PepperColour::Red, core::Clutter::Low, 1);
    auto d = core::writeSynthDataset(spec, m_dir->file("data"));
    QVERIFY2(d.ok(), d.ok() ? "" : d.error().message().c_str());
    m_manifest = QString::fromStdString(m_dir->file("data/manifest.json"));
    m_cache = QString::fromStdString(m_dir->file("cache"));
  }

  void runWithoutDatasetIsDisabled() {
    ui::TuningPanel panel;
    auto* run = panel.findChild<QPushButton*>("tuneRun");
    QVERIFY(run);
    QVERIFY(!run->isEnabled());
    QCOMPARE(panel.cacheDirectory(),
             QStandardPaths::writableLocation(QStandardPaths::CacheLocation) + "/tune");
    QVERIFY(!panel.tuneOptions().ok());
    panel.start();  // nothing to run on: stays idle
    QVERIFY(!panel.isRunning());
    panel.setDataset(m_manifest);
    QVERIFY(run->isEnabled());
    QCOMPARE(panel.split(), QString("50-50"));
    panel.setKernels({});
    QVERIFY(!run->isEnabled());
    panel.setKernels({core::Kernel::Rbf});
    panel.setDataset(QString());
    QVERIFY(!run->isEnabled());
    QVERIFY(!panel.heatMap(core::Kernel::Rbf));
  }

  void presetGridsLayOutWithoutOverlaps() {
    // The presets' maps (no fitting: made-up means) keep every cell apart and clickable.
    auto cells = core::paperGrid({core::Kernel::Linear, core::Kernel::Rbf});
    const auto libsvm = core::libsvmGrid({core::Kernel::Poly});
    cells.insert(cells.end(), libsvm.begin(), libsvm.end());
    std::vector<double> means(cells.size());
    std::vector<std::vector<double>> folds(cells.size());
    for (std::size_t c = 0; c < cells.size(); ++c) {
      means[c] = c % 7 == 3 ? std::nan("") : 0.4 + 0.5 * std::sin(double(c));
      folds[c] = {means[c], means[c]};
    }
    int shot = 0;
    for (const auto& layout : core::tuneHeatmapLayouts(cells)) {
      ui::TuneHeatMap map(layout);
      map.setResults(means, folds, -0.1, 0.9);
      map.resize(map.sizeHint());
      map.show();
      QVERIFY(QTest::qWaitForWindowExposed(&map));
      QSignalSpy clicked(&map, &ui::TuneHeatMap::cellClicked);
      int finished = 0;
      for (int g = 0; g < map.gammaCount(); ++g)
        for (int c = 0; c < map.cCount(); ++c) {
          const QRect r = map.cellRect(g, c);
          QVERIFY(map.rect().contains(r));
          int gg = -1, cc = -1;
          QVERIFY(map.cellAt(r.center(), &gg, &cc));
          QCOMPARE(gg, g);
          QCOMPARE(cc, c);
          if (c + 1 < map.cCount())
            QVERIFY(!r.intersects(map.cellRect(g, c + 1)));
          if (g + 1 < map.gammaCount())
            QVERIFY(map.cellRect(g + 1, c).bottom() < r.top());  // higher gamma above
          QTest::mouseClick(&map, Qt::LeftButton, {}, r.center());
          finished += map.isFinished(g, c);
        }
      QCOMPARE(clicked.count(), finished);
      QCOMPARE(map.finishedCount(), finished);
      const QImage image = map.toImage(map.size());
      QCOMPARE(image.size(), map.size());
      QVERIFY(map.grab().save(screenshotPath(QString("tuning-preset-%1.png").arg(shot++))));
    }
    QCOMPARE(shot, 3);
  }

  void gridFillsInWithCoreNumbersAndAClickChoosesTheCell() {
    ui::TuningPanel panel;
    smallGrid(panel);
    panel.resize(760, 700);
    panel.show();
    QVERIFY(QTest::qWaitForWindowExposed(&panel));
    QSignalSpy rowSpy(&panel, &ui::TuningPanel::rowFinished);
    QSignalSpy cellSpy(&panel, &ui::TuningPanel::cellFinished);
    QSignalSpy finished(&panel, &ui::TuningPanel::finished);
    QElapsedTimer clock;
    clock.start();
    panel.start();
    QVERIFY(panel.isRunning());
    QVERIFY(panel.heatMap(core::Kernel::Rbf));  // laid out at once, filled as fits finish
    QVERIFY(!panel.heatMap(core::Kernel::Linear));
    QCOMPARE(panel.heatMap(core::Kernel::Rbf)->finishedCount(), 0);
    QVERIFY(finished.wait(120000));
    const qint64 firstRun = clock.elapsed();
    QCOMPARE(finished.count(), 1);
    QCOMPARE(finished.first().at(0).toBool(), false);
    QVERIFY(!panel.isRunning());

    // One rowFinished per fit (cell x fold), counting up; one cellFinished per cell.
    QCOMPARE(panel.runFolds(), 2);
    QCOMPARE(rowSpy.count(), 4 * 2);
    for (int i = 0; i < rowSpy.count(); ++i)
      QCOMPARE(rowSpy.at(i).at(0).toInt(), i + 1);
    QCOMPARE(cellSpy.count(), 4);
    QCOMPARE(panel.rows().size(), std::size_t(8));

    ui::TuneHeatMap* map = panel.heatMap(core::Kernel::Rbf);
    QVERIFY(map);
    QCOMPARE(map->gammaCount(), 2);
    QCOMPARE(map->cCount(), 2);
    QCOMPARE(map->finishedCount(), 4);

    // The same options straight through core give the same numbers.
    auto options = panel.tuneOptions();
    QVERIFY(options.ok());
    core::TuneOptions o = options.value();
    QCOMPARE(o.cells.size(), std::size_t(4));
    QCOMPARE(o.train.size(), std::size_t(3));
    o.outDir = m_dir->file("core-tune");
    // Its own feature cache: features computed afresh, not read back from what the panel wrote.
    o.cacheDir = m_dir->file("core-cache");
    auto direct = core::runTune(o);
    QVERIFY2(direct.ok(), direct.ok() ? "" : direct.error().message().c_str());
    const auto means = core::meanAucPerCell(o.cells, direct.value().rows);
    for (std::size_t c = 0; c < o.cells.size(); ++c) {
      const QPoint at = indexOf(*map, o.cells[c]);
      QVERIFY(at.x() >= 0);
      QCOMPARE(map->value(at.x(), at.y()), means[c]);
      // Per-fold AUCs are core's rows.
      const auto folds = map->foldAucs(at.x(), at.y());
      QCOMPARE(folds.size(), std::size_t(2));
      for (const auto& r : direct.value().rows)
        if (r.cell == o.cells[c])
          QCOMPARE(folds[static_cast<std::size_t>(r.fold)], r.aucPr);
    }
    QCOMPARE(panel.rows().size(), direct.value().rows.size());
    for (std::size_t i = 0; i < panel.rows().size(); ++i) {
      QVERIFY(panel.rows()[i].cell == direct.value().rows[i].cell);
      QCOMPARE(panel.rows()[i].fold, direct.value().rows[i].fold);
      QCOMPARE(panel.rows()[i].aucPr, direct.value().rows[i].aucPr);
    }

    // The outlined cell is the highest, and core's best.
    int bestGamma = -1, bestC = -1;
    QVERIFY(map->bestCell(&bestGamma, &bestC));
    double highest = -1;
    for (int g = 0; g < 2; ++g)
      for (int c = 0; c < 2; ++c)
        highest = std::max(highest, map->value(g, c));
    QCOMPARE(map->value(bestGamma, bestC), highest);
    QCOMPARE(map->spec().bestRow, bestGamma);
    QCOMPARE(map->spec().bestCol, bestC);
    QCOMPARE(map->gamma(bestGamma), direct.value().best.gamma);
    QCOMPARE(map->C(bestC), direct.value().best.C);
    core::TuneCell panelBest;
    double panelAuc = 0;
    QVERIFY(panel.bestCell(&panelBest, &panelAuc));
    QVERIFY(panelBest == direct.value().best);
    QCOMPARE(panelAuc, direct.value().bestMeanAucPr);
    QVERIFY(panel.statusText().contains("Best so far"));

    // Features were cached once per training cloud, in the panel's cache folder (and the
    // direct run's in its own).
    QCOMPARE(filesIn(m_cache), std::size_t(3));
    QCOMPARE(filesIn(QString::fromStdString(o.cacheDir)), std::size_t(3));

    const QString shot = screenshotPath("tuning-panel.png");
    QVERIFY(panel.grab().save(shot));
    qInfo("screenshot: %s", qPrintable(shot));

    // Hovering shows the cell's numbers.
    const QPoint centre = map->cellRect(bestGamma, bestC).center();
    const QString tip = map->cellToolTip(bestGamma, bestC);
    QVERIFY(tip.contains("rbf"));
    QVERIFY(tip.contains(QString("gamma %1").arg(map->gamma(bestGamma), 0, 'g', 6)));
    QVERIFY(tip.contains(QString("C %1").arg(map->C(bestC), 0, 'g', 6)));
    QVERIFY(tip.contains(QString::number(map->value(bestGamma, bestC), 'f', 4)));
    for (double f : map->foldAucs(bestGamma, bestC))
      QVERIFY(tip.contains(QString::number(f, 'f', 4)));
    QTest::mouseMove(map, centre);
    QHelpEvent help(QEvent::ToolTip, centre, map->mapToGlobal(centre));
    QApplication::sendEvent(map, &help);
    QTRY_VERIFY(QToolTip::isVisible());
    QCOMPARE(QToolTip::text(), tip);
    QToolTip::hideText();

    // A real click on each cell's centre asks for exactly that setting.
    QSignalSpy chosen(&panel, &ui::TuningPanel::settingChosen);
    for (int g = 0; g < 2; ++g)
      for (int c = 0; c < 2; ++c) {
        const QRect rect = map->cellRect(g, c);
        QVERIFY(!rect.isEmpty());
        QTest::mouseClick(map, Qt::LeftButton, {}, rect.center());
        QCOMPARE(chosen.count(), 1);
        const auto args = chosen.takeFirst();
        QCOMPARE(args.at(0).value<core::Kernel>(), core::Kernel::Rbf);
        QCOMPARE(args.at(1).toDouble(), map->gamma(g));
        QCOMPARE(args.at(2).toDouble(), map->C(c));
      }
    // Outside the cells: nothing.
    QTest::mouseClick(map, Qt::LeftButton, {}, QPoint(2, 2));
    QCOMPARE(chosen.count(), 0);

    // CSV export round-trips the numbers.
    QString error;
    const QString csv = QString::fromStdString(m_dir->file("export/tune.csv"));
    QDir().mkpath(QFileInfo(csv).path());
    QVERIFY2(panel.exportCsv(csv, &error), qPrintable(error));
    const auto back = core::readTuneCsv(csv.toStdString());
    QCOMPARE(back.size(), panel.rows().size());
    for (std::size_t i = 0; i < back.size(); ++i) {
      QVERIFY(back[i].cell == panel.rows()[i].cell);
      QCOMPARE(back[i].fold, panel.rows()[i].fold);
      QCOMPARE(back[i].aucPr, panel.rows()[i].aucPr);
      QCOMPARE(back[i].averagePrecision, panel.rows()[i].averagePrecision);
      QCOMPARE(back[i].supportVectors, panel.rows()[i].supportVectors);
    }
    QVERIFY(!panel.exportCsv(QString::fromStdString(m_dir->file("no/such/folder/t.csv")), &error));
    QVERIFY(!error.isEmpty());

    // PNG export: a real image, with the best cell's red outline in it.
    const QString png = QString::fromStdString(m_dir->file("export/heatmap.png"));
    QVERIFY2(panel.exportPng(png, &error), qPrintable(error));
    QImage image(png);
    QVERIFY(!image.isNull());
    QVERIFY(image.width() >= 200 && image.height() >= 100);
    bool red = false;
    for (int y = 0; y < image.height() && !red; ++y)
      for (int x = 0; x < image.width() && !red; ++x)
        red = image.pixel(x, y) == qRgb(255, 0, 0);
    QVERIFY(red);
    image.save(screenshotPath("tuning-export.png"));

    // A second run reuses the cached features.
    finished.clear();
    clock.restart();
    panel.start();
    QVERIFY(finished.wait(120000));
    qInfo("first run %lld ms, second run %lld ms", firstRun, clock.elapsed());
    QCOMPARE(filesIn(m_cache), std::size_t(3));
    QCOMPARE(panel.heatMap(core::Kernel::Rbf)->finishedCount(), 4);
  }

  void exportedPlanRunElsewhereLoadsIntoTheHeatMap() {
    // Export the grid as a cluster plan, compute its cells as the array tasks would (core's
    // runTunePlanCell), one left out, and load them: the heat map shows exactly those cells
    // with core's numbers, and the status names the missing one.
    ui::TuningPanel panel;
    smallGrid(panel);
    panel.resize(760, 700);
    panel.show();
    QVERIFY(QTest::qWaitForWindowExposed(&panel));
    auto* exportButton = panel.findChild<QPushButton*>("tuneExportPlan");
    auto* loadButton = panel.findChild<QPushButton*>("tuneLoadCollected");
    QVERIFY(exportButton && loadButton);
    QVERIFY(exportButton->isEnabled());
    const QString plan = QString::fromStdString(m_dir->file("cluster-plan"));
    QString error;
    QVERIFY2(panel.exportPlan(plan, &error), qPrintable(error));
    QVERIFY(QFileInfo::exists(plan + "/plan.json"));
    QVERIFY(QFileInfo::exists(plan + "/tune.sbatch"));
    for (std::size_t k : {0u, 1u, 3u}) {
      auto cell = core::runTunePlanCell(plan.toStdString(), k);
      QVERIFY2(cell.ok(), cell.ok() ? "" : cell.error().message().c_str());
    }
    // The form changed meanwhile: loading puts the plan's settings back, so the form says
    // what the heat map shows (and running it again would compute the same grid).
    panel.setKernels({core::Kernel::Linear, core::Kernel::Poly});
    panel.setGridPreset(ui::TuningPanel::GridPreset::Paper);
    panel.setFolds(5);
    panel.setMaxSamples(100);
    QVERIFY2(panel.loadCollected(plan, &error), qPrintable(error));
    QCOMPARE(panel.kernels(), std::vector<core::Kernel>({core::Kernel::Rbf}));
    QCOMPARE(int(panel.gridPreset()), int(ui::TuningPanel::GridPreset::Custom));
    QCOMPARE(panel.folds(), 2);
    QCOMPARE(panel.maxSamples(), std::size_t(800));
    QVERIFY(!panel.validateOnTest());
    QCOMPARE(panel.split(), QString("50-50"));
    {
      auto again = panel.tuneOptions();
      QVERIFY(again.ok());
      auto planned = core::readTunePlan(plan.toStdString());
      QVERIFY(planned.ok());
      QVERIFY(again.value().cells == planned.value().options.cells);
    }
    QCOMPARE(panel.cells().size(), std::size_t(4));
    QCOMPARE(panel.rows().size(), std::size_t(3 * 2));
    QVERIFY2(panel.statusText().contains("missing cell 2"), qPrintable(panel.statusText()));
    ui::TuneHeatMap* map = panel.heatMap(core::Kernel::Rbf);
    QVERIFY(map);
    QCOMPARE(map->finishedCount(), 3);
    auto collection = core::readTuneCells(plan.toStdString());
    QVERIFY(collection.ok());
    const auto& cells = collection.value().plan.options.cells;
    const auto means = core::meanAucPerCell(cells, collection.value().rows);
    for (std::size_t c : {0u, 1u, 3u}) {
      const QPoint at = indexOf(*map, cells[c]);
      QVERIFY(at.x() >= 0);
      QCOMPARE(map->value(at.x(), at.y()), means[c]);
    }
    const QPoint missing = indexOf(*map, cells[2]);
    QVERIFY(std::isnan(map->value(missing.x(), missing.y())));
    QTest::qWait(200);  // the new maps are shown by the event loop
    QVERIFY(map->isVisible());
    const QString shot = screenshotPath("tuning-panel-collected.png");
    QVERIFY(panel.grab().save(shot));

    // The last cell in: all four, and the best is core's collect's.
    QVERIFY(core::runTunePlanCell(plan.toStdString(), 2).ok());
    QVERIFY2(panel.loadCollected(plan, &error), qPrintable(error));
    map = panel.heatMap(core::Kernel::Rbf);  // the maps are rebuilt for the loaded grid
    QVERIFY(map);
    QCOMPARE(map->finishedCount(), 4);
    QVERIFY2(panel.statusText().contains("Collected all 4 cells"), qPrintable(panel.statusText()));
    auto collected = core::collectTunePlan(plan.toStdString());
    QVERIFY(collected.ok());
    core::TuneCell best;
    double auc = 0;
    QVERIFY(panel.bestCell(&best, &auc));
    QVERIFY(best == collected.value().best);
    QCOMPARE(auc, collected.value().bestMeanAucPr);

    // A folder without a plan is refused with the file named, and the panel keeps its maps.
    QVERIFY(!panel.loadCollected(QString::fromStdString(m_dir->file("no-plan")), &error));
    QVERIFY2(error.contains("plan.json"), qPrintable(error));
    QCOMPARE(panel.heatMap(core::Kernel::Rbf)->finishedCount(), 4);
  }

  void screeningRefitsTheBestCellsAndChoosesAmongThem() {
    // 9 cells screened on 200 points a fold, the best 3 fitted again on 800: every cell has
    // one row a fold (a refitted cell's screening row replaced), the best is one of the three
    // and the one core's screened run picks.
    ui::TuningPanel panel;
    smallGrid(panel);
    panel.setGrid({0.001, 0.01, 0.1}, {1, 10, 100});
    auto* screen = panel.findChild<QSpinBox*>("tuneScreen");
    QVERIFY(screen);
    screen->setValue(200);
    QSignalSpy finished(&panel, &ui::TuningPanel::finished);
    panel.start();
    QVERIFY(finished.wait(120000));
    QCOMPARE(finished.first().at(0).toBool(), false);
    QCOMPARE(panel.rows().size(), std::size_t(9 * 2));
    std::vector<core::TuneCell> refitted;
    for (const auto& r : panel.rows()) {
      QVERIFY(r.maxSamples == 800 || r.maxSamples == 200);
      if (r.maxSamples == 800 && r.fold == 0)
        refitted.push_back(r.cell);
    }
    QCOMPARE(refitted.size(), std::size_t(3));
    QCOMPARE(panel.heatMap(core::Kernel::Rbf)->finishedCount(), 9);
    core::TuneCell best;
    double auc = 0;
    QVERIFY(panel.bestCell(&best, &auc));
    QVERIFY(std::find(refitted.begin(), refitted.end(), best) != refitted.end());

    auto options = panel.tuneOptions();
    QVERIFY(options.ok());
    core::TuneOptions o = options.value();
    QCOMPARE(o.screenSamples, std::size_t(200));
    o.outDir = m_dir->file("core-screened");
    o.cacheDir = m_cache.toStdString();
    auto direct = core::runTune(o);
    QVERIFY2(direct.ok(), direct.ok() ? "" : direct.error().message().c_str());
    QVERIFY(direct.value().refitted == refitted);
    QVERIFY(direct.value().best == best);
    QCOMPARE(direct.value().bestMeanAucPr, auc);
  }

  void cancelKeepsFinishedCellsAndThePanelStaysUsable() {
    ui::TuningPanel panel;
    smallGrid(panel);
    panel.setKernels({core::Kernel::Rbf, core::Kernel::Linear});
    panel.setGrid({0.001, 0.01, 0.1, 1}, {1, 10, 100, 1000});  // 16 rbf + 4 linear cells
    panel.setThreads(1);
    panel.resize(760, 900);
    panel.show();
    QVERIFY(QTest::qWaitForWindowExposed(&panel));
    auto* cancelButton = panel.findChild<QPushButton*>("tuneCancel");
    auto* runButton = panel.findChild<QPushButton*>("tuneRun");
    QVERIFY(cancelButton && runButton);
    QSignalSpy finished(&panel, &ui::TuningPanel::finished);
    QSignalSpy cellSpy(&panel, &ui::TuningPanel::cellFinished);
    // Cancel with the button as soon as the first cell is complete.
    connect(&panel, &ui::TuningPanel::cellFinished, this, [&] {
      if (cancelButton->isEnabled())
        QTest::mouseClick(cancelButton, Qt::LeftButton);
    });
    QTest::mouseClick(runButton, Qt::LeftButton);
    QVERIFY(panel.isRunning());
    QVERIFY(!runButton->isEnabled());
    QVERIFY(finished.wait(120000));
    QCOMPARE(finished.first().at(0).toBool(), true);
    QVERIFY(!panel.isRunning());
    const std::size_t kept = panel.rows().size();
    QVERIFY(kept >= 2 && kept < 40);
    QVERIFY(cellSpy.count() >= 1);
    QVERIFY(panel.statusText().contains("Cancelled"));
    QTest::qWait(300);  // nothing more arrives after the end
    QCOMPARE(panel.rows().size(), kept);

    // The finished cells stay on the maps; the others are unfinished and do not click.
    int finishedCells = 0;
    for (auto kernel : {core::Kernel::Rbf, core::Kernel::Linear})
      if (auto* map = panel.heatMap(kernel))
        finishedCells += map->finishedCount();
    QCOMPARE(finishedCells, cellSpy.count());
    QVERIFY(finishedCells < 20);
    ui::TuneHeatMap* map = panel.heatMap(core::Kernel::Rbf);
    QVERIFY(map);
    QSignalSpy chosen(&panel, &ui::TuningPanel::settingChosen);
    for (int g = 0; g < map->gammaCount(); ++g)
      for (int c = 0; c < map->cCount(); ++c)
        if (!map->isFinished(g, c)) {
          QTest::mouseClick(map, Qt::LeftButton, {}, map->cellRect(g, c).center());
          QVERIFY(map->cellToolTip(g, c).contains("not finished"));
        }
    QCOMPARE(chosen.count(), 0);
    QString error;
    const QString csv = QString::fromStdString(m_dir->file("cancelled.csv"));
    QVERIFY(panel.exportCsv(csv, &error));
    QCOMPARE(core::readTuneCsv(csv.toStdString()).size(), kept);
    QVERIFY(panel.exportPng(QString::fromStdString(m_dir->file("cancelled.png")), &error));
    QVERIFY(panel.grab().save(screenshotPath("tuning-cancelled.png")));

    // Usable again: a small run, validated on the test clouds (one fold: a row per cell).
    QVERIFY(runButton->isEnabled());
    QVERIFY(!cancelButton->isEnabled());
    disconnect(&panel, &ui::TuningPanel::cellFinished, this, nullptr);
    panel.setKernels({core::Kernel::Linear});
    panel.setGrid({}, {1, 10});
    panel.setValidateOnTest(true);
    QSignalSpy rowSpy(&panel, &ui::TuningPanel::rowFinished);
    finished.clear();
    cellSpy.clear();
    panel.start();
    QVERIFY(finished.wait(120000));
    QCOMPARE(finished.first().at(0).toBool(), false);
    QCOMPARE(panel.runFolds(), 1);
    QCOMPARE(rowSpy.count(), 2);
    QCOMPARE(cellSpy.count(), 2);
    QVERIFY(!panel.heatMap(core::Kernel::Rbf));
    QCOMPARE(panel.heatMap(core::Kernel::Linear)->gammaCount(), 1);
    QCOMPARE(panel.heatMap(core::Kernel::Linear)->finishedCount(), 2);
  }

  void destroyingARunningPanelCancelsAndWaits() {
    auto panel = std::make_unique<ui::TuningPanel>();
    smallGrid(*panel);
    panel->setGrid({0.001, 0.01, 0.1, 1}, {1, 10, 100, 1000});
    panel->start();
    QVERIFY(panel->isRunning());
    QSignalSpy rowSpy(panel.get(), &ui::TuningPanel::rowFinished);
    QVERIFY(rowSpy.wait(120000));
    QElapsedTimer clock;
    clock.start();
    panel.reset();
    QVERIFY2(clock.elapsed() < 30000, "the destructor should stop the run quickly");
    QTest::qWait(100);  // late posts from the worker must not reach the dead panel
  }
};

int main(int argc, char** argv) {
  QSurfaceFormat::setDefaultFormat(peduncle::ui::CloudView::defaultSurfaceFormat());
  QApplication app(argc, argv);
  QApplication::setOrganizationName("PeduncleStudioTuningTests");
  TuningPanelTest test;
  return QTest::qExec(&test, argc, argv);
}

#include "TuningPanelTest.moc"
