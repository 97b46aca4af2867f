// GUI tests of the precision-recall chart: legend texts, picking a threshold with a real click,
// the operating-point marker and its label, decimation of large curves, and PNG export.

#include <QDir>
#include <QElapsedTimer>
#include <QFileInfo>
#include <QSignalSpy>
#include <QTemporaryDir>
#include <QtCharts/QChart>
#include <QtCharts/QChartView>
#include <QtCharts/QLineSeries>
#include <QtCharts/QScatterSeries>
#include <QtTest/QtTest>

#include <cmath>
#include <random>
#include <set>

#include "peduncle/core/eval/Evaluate.h"
#include "peduncle/ui/PrChartView.h"

using namespace peduncle;
QT_CHARTS_USE_NAMESPACE

namespace {

/// Scores of a classifier whose positives (a `positiveShare` of `n` points) score about
/// `separation` standard deviations above the negatives.
struct Scored {
  std::vector<float> scores;
  std::vector<uint8_t> positive;
};

Scored makeScores(std::size_t n, double separation, double positiveShare, uint32_t seed) {
  std::mt19937 rng(seed);
  std::bernoulli_distribution isPositive(positiveShare);
  std::normal_distribution<float> noise(0.0f, 1.0f);
  Scored s;
  for (std::size_t i = 0; i < n; ++i) {
    const bool p = isPositive(rng);
    s.positive.push_back(p ? 1 : 0);
    s.scores.push_back(noise(rng) + (p ? float(separation) : 0.0f));
  }
  return s;
}

core::PrCurve curveOf(const Scored& s) {
  return core::precisionRecall(s.scores, s.positive).value();
}

QChart* chartOf(const ui::PrChartView& view) {
  auto* chartView = view.findChild<QChartView*>();
  return chartView ? chartView->chart() : nullptr;
}

/// The curves' line series, first the overall one.
std::vector<QLineSeries*> lineSeries(const ui::PrChartView& view) {
  std::vector<QLineSeries*> out;
  for (QAbstractSeries* s : chartOf(view)->series())
    if (s->type() == QAbstractSeries::SeriesTypeLine && s->objectName() != "operatingPointPatch")
      out.push_back(static_cast<QLineSeries*>(s));
  return out;
}

/// Every point drawn for the overall curve: its series and the detour through the operating
/// point when decimation dropped it.
QVector<QPointF> overallDrawn(const ui::PrChartView& view) {
  QVector<QPointF> points = lineSeries(view).front()->pointsVector();
  for (QAbstractSeries* s : chartOf(view)->series())
    if (s->objectName() == "operatingPointPatch")
      points += static_cast<QLineSeries*>(s)->pointsVector();
  return points;
}

QScatterSeries* markerSeries(const ui::PrChartView& view) {
  for (QAbstractSeries* s : chartOf(view)->series())
    if (s->type() == QAbstractSeries::SeriesTypeScatter)
      return static_cast<QScatterSeries*>(s);
  return nullptr;
}

bool containsPoint(const QVector<QPointF>& points, const QPointF& p) {
  return std::any_of(points.begin(), points.end(),
                     [&](const QPointF& q) { return q.x() == p.x() && q.y() == p.y(); });
}

double distance(const QPoint& a, const QPoint& b) {
  return std::hypot(double(a.x() - b.x()), double(a.y() - b.y()));
}

/// Share of pixels whose colours differ.
double differingShare(const QImage& a, const QImage& b) {
  if (a.size() != b.size())
    return 1.0;
  std::size_t differing = 0;
  for (int y = 0; y < a.height(); ++y)
    for (int x = 0; x < a.width(); ++x)
      if (a.pixel(x, y) != b.pixel(x, y))
        ++differing;
  return double(differing) / double(a.width() * a.height());
}

std::size_t distinctColours(const QImage& image) {
  std::set<QRgb> colours;
  for (int y = 0; y < image.height(); y += 2)
    for (int x = 0; x < image.width(); x += 2)
      colours.insert(image.pixel(x, y));
  return colours.size();
}

}  // namespace

class PrChartViewTest : public QObject {
  Q_OBJECT

 private:
  /// A shown chart of one small, well-spread overall curve and two group curves.
  struct Shown {
    Scored scored = makeScores(120, 1.5, 0.35, 11);
    core::PrCurve overall = curveOf(scored);
    ui::PrChartView view;

    bool show() {
      view.setCurves({{"all", overall},
                      {"red", curveOf(makeScores(80, 2.5, 0.3, 12))},
                      {"green", curveOf(makeScores(60, 0.8, 0.3, 13))}});
      view.resize(820, 620);
      view.show();
      return QTest::qWaitForWindowExposed(&view);
    }
    /// A real click through the window system at a widget position.
    void click(const QPoint& at) {
      QTest::mouseClick(view.windowHandle(), Qt::LeftButton, {}, view.mapTo(view.window(), at));
    }
    /// Indices of curve points at least `pixels` away from every other point on screen.
    std::vector<std::size_t> isolatedPoints(double pixels) const {
      std::vector<QPoint> at;
      for (double t : overall.thresholds)
        at.push_back(view.positionOfThreshold(t));
      std::vector<std::size_t> out;
      for (std::size_t i = 0; i < at.size(); ++i) {
        bool alone = true;
        for (std::size_t j = 0; j < at.size() && alone; ++j)
          alone = i == j || distance(at[i], at[j]) >= pixels;
        if (alone)
          out.push_back(i);
      }
      return out;
    }
  };

 private slots:
  void legendShowsAucAndApOfEachCurve() {
    const core::PrCurve all = curveOf(makeScores(500, 1.2, 0.2, 1));
    const core::PrCurve trip1 = curveOf(makeScores(300, 2.0, 0.2, 2));
    const core::PrCurve trip2 = curveOf(makeScores(200, 0.5, 0.2, 3));
    ui::PrChartView view;
    view.setCurves({{"all", all}, {"trip 1", trip1}, {"trip 2", trip2}});
    view.resize(820, 620);
    view.show();
    QVERIFY(QTest::qWaitForWindowExposed(&view));
    const QStringList texts = view.legendTexts();
    QCOMPARE(texts.size(), 3);
    const std::vector<std::pair<QString, const core::PrCurve*>> expected = {
        {"all", &all}, {"trip 1", &trip1}, {"trip 2", &trip2}};
    for (int i = 0; i < 3; ++i) {
      const auto& [name, curve] = expected[static_cast<std::size_t>(i)];
      QCOMPARE(texts[i], QString("%1  AUC %2  AP %3")
                             .arg(name, QString::number(curve->aucPr, 'f', 3),
                                  QString::number(curve->averagePrecision, 'f', 3)));
    }
    // The three curves really differ, so the texts prove each entry uses its own curve.
    QVERIFY(texts[1].mid(texts[1].indexOf("AUC")) != texts[2].mid(texts[2].indexOf("AUC")));
    // One line series per curve, the marker kept out of the legend.
    QCOMPARE(lineSeries(view).size(), std::size_t(3));
    QVERIFY(markerSeries(view));

    view.clear();
    QVERIFY(view.legendTexts().isEmpty());
    QCOMPARE(view.positionOfThreshold(0.0), QPoint(-1, -1));
    QVERIFY(lineSeries(view).empty());
  }

  void legendFitsManyCurvesAndNarrowWidgets() {
    const core::PrCurve curve = curveOf(makeScores(300, 1.0, 0.3, 4));
    const QString numbers = QString("  AUC %1  AP %2")
                                .arg(QString::number(curve.aucPr, 'f', 3),
                                     QString::number(curve.averagePrecision, 'f', 3));
    ui::PrChartView view;
    // Names are plain text, not HTML.
    const QString odd = "<b>ft2 & co</b>";
    std::vector<ui::PrChartView::Curve> curves = {{"all", curve}, {odd, curve}};
    view.setCurves(curves);
    view.resize(820, 620);
    view.show();
    QVERIFY(QTest::qWaitForWindowExposed(&view));
    QCOMPARE(view.legendTexts(), QStringList({"all" + numbers, odd + numbers}));

    // Forty per-cloud curves: as many as fit below the plot, the rest counted.
    for (int i = 0; i < 40; ++i)
      curves.push_back({QString("ft1_%1").arg(i, 3, 10, QChar('0')), curve});
    view.setCurves(curves);
    QTRY_VERIFY(view.legendTexts().size() > 6);
    QVERIFY(view.legendTexts().size() < 42);
    QCOMPARE(view.legendTexts().front(), "all" + numbers);
    view.resize(1260, 1000);
    QTRY_COMPARE(view.legendTexts().size(), 42);

    // Too narrow for a long name: the name is shortened, the numbers stay whole.
    const QString longName = "field trip 2, green and mixed peppers, second half of the season";
    view.setCurves({{"all", curve}, {longName, curve}});
    view.resize(340, 300);
    QTRY_VERIFY(view.legendTexts().value(1) != longName + numbers);
    const QStringList narrow = view.legendTexts();
    QCOMPARE(narrow.size(), 2);
    QVERIFY2(narrow[1].endsWith(numbers), qPrintable(narrow[1]));
    QVERIFY2(narrow[1].startsWith("field"), qPrintable(narrow[1]));
    QCOMPARE(narrow[0], "all" + numbers);
    QTest::qWait(100);  // the chart's own layout runs from the event loop
    if (qEnvironmentVariableIsSet("PEDUNCLE_SCREENSHOT_DIR"))
      view.grab().save(qEnvironmentVariable("PEDUNCLE_SCREENSHOT_DIR") + "/prchart-narrow.png");
  }

  void clickPicksTheNearestPointsThreshold() {
    Shown s;
    QVERIFY(s.show());
    QSignalSpy picked(&s.view, &ui::PrChartView::thresholdPicked);
    const std::vector<std::size_t> isolated = s.isolatedPoints(8.0);
    QVERIFY2(isolated.size() >= 3, "the test curve needs points apart from the others");
    for (std::size_t k : {isolated.front(), isolated[isolated.size() / 2], isolated.back()}) {
      const double t = s.overall.thresholds[k];
      const QPoint at = s.view.positionOfThreshold(t);
      QVERIFY(s.view.rect().contains(at));
      picked.clear();
      s.click(at);
      QCOMPARE(picked.count(), 1);
      QCOMPARE(picked.front().front().toDouble(), t);  // exactly that point's threshold
    }
    // A click a few pixels off the point still picks it.
    const double t = s.overall.thresholds[isolated.front()];
    picked.clear();
    s.click(s.view.positionOfThreshold(t) + QPoint(2, -2));
    QCOMPARE(picked.count(), 1);
    QCOMPARE(picked.front().front().toDouble(), t);
    // Outside the plot (the widget's corner, by the legend) picks nothing.
    picked.clear();
    s.click(QPoint(2, s.view.height() - 3));
    QCOMPARE(picked.count(), 0);
  }

  void dragFollowsTheCurve() {
    Shown s;
    QVERIFY(s.show());
    QSignalSpy picked(&s.view, &ui::PrChartView::thresholdPicked);
    const std::vector<std::size_t> isolated = s.isolatedPoints(8.0);
    QVERIFY(isolated.size() >= 2);
    const double from = s.overall.thresholds[isolated.front()];
    const double to = s.overall.thresholds[isolated.back()];
    QWindow* window = s.view.windowHandle();
    const QPoint a = s.view.mapTo(s.view.window(), s.view.positionOfThreshold(from));
    const QPoint b = s.view.mapTo(s.view.window(), s.view.positionOfThreshold(to));
    QTest::mousePress(window, Qt::LeftButton, {}, a);
    QTest::mouseMove(window, b);
    QTest::mouseRelease(window, Qt::LeftButton, {}, b);
    QVERIFY(picked.count() >= 2);
    QCOMPARE(picked.front().front().toDouble(), from);
    QCOMPARE(picked.back().front().toDouble(), to);
  }

  void operatingPointShowsTheGivenCounts() {
    Shown s;
    QVERIFY(s.show());
    QVERIFY(s.view.markerText().isEmpty());
    QCOMPARE(markerSeries(s.view)->count(), 0);

    // The label shows the caller's numbers, whatever they are.
    core::Confusion counts;
    counts.tp = 30;
    counts.fp = 10;
    counts.fn = 20;
    counts.tn = 40;
    s.view.setOperatingPoint(0.25, counts);
    QCOMPARE(s.view.threshold(), 0.25);
    const QString text = s.view.markerText();
    for (const char* part : {"precision 0.750", "recall 0.600", "F1 0.667", "threshold 0.25",
                             "TP 30", "FP 10", "FN 20"})
      QVERIFY2(text.contains(part), qPrintable(text + " lacks " + part));

    // With core's counts at a threshold, on or between the curve's thresholds, the marker sits
    // on the curve point with those very precision and recall.
    const auto& th = s.overall.thresholds;
    for (double t : {th[3], th[th.size() / 2], 0.5 * (th[10] + th[11]), th.back() - 1.0}) {
      const core::Confusion c = core::confusionAt(s.scored.scores, s.scored.positive, t);
      s.view.setOperatingPoint(t, c);
      QCOMPARE(markerSeries(s.view)->count(), 1);
      const QPointF marker = markerSeries(s.view)->at(0);
      QCOMPARE(marker.x(), c.recall());
      QCOMPARE(marker.y(), c.precision());
      QVERIFY(s.view.markerText().contains(QString("F1 %1").arg(c.f1(), 0, 'f', 3)));
      QVERIFY(containsPoint(overallDrawn(s.view), marker));
    }
    // New curves hide the marker: its counts belonged to the old ones.
    s.view.setCurves({{"all", s.overall}});
    QVERIFY(s.view.markerText().isEmpty());
    QCOMPARE(markerSeries(s.view)->count(), 0);
  }

  void largeCurvesAreDecimatedKeepingTheirShape() {
    const Scored big = makeScores(200000, 1.0, 0.15, 21);
    const core::PrCurve overall = curveOf(big);
    const core::PrCurve group = curveOf(makeScores(120000, 1.6, 0.15, 22));
    QVERIFY(overall.thresholds.size() > 150000);
    ui::PrChartView view;
    view.setCurves({{"all", overall}, {"trip 1", group}});
    view.resize(820, 620);
    view.show();
    QVERIFY(QTest::qWaitForWindowExposed(&view));
    const std::size_t bound = ui::PrChartView::kMaxDrawnPoints + 1;
    const std::vector<QLineSeries*> series = lineSeries(view);
    QCOMPARE(series.size(), std::size_t(2));
    for (std::size_t i = 0; i < 2; ++i) {
      const core::PrCurve& c = i == 0 ? overall : group;
      const QVector<QPointF> points = series[i]->pointsVector();
      QVERIFY2(std::size_t(points.size()) <= bound, qPrintable(QString::number(points.size())));
      QVERIFY(points.size() > 500);
      QCOMPARE(points.front(), QPointF(0.0, 1.0));
      QCOMPARE(points.back(), QPointF(c.recall.back(), c.precision.back()));
      // Each narrow recall column keeps the lowest and highest precision the curve reaches
      // in it, so the drawn envelope is the curve's.
      const int columns = 250;
      std::vector<double> lo(columns, 2.0), hi(columns, -1.0), dlo(columns, 2.0),
          dhi(columns, -1.0);
      auto column = [&](double r) { return std::min(columns - 1, int(r * columns)); };
      for (std::size_t j = 0; j < c.recall.size(); ++j) {
        const int k = column(c.recall[j]);
        lo[k] = std::min(lo[k], c.precision[j]);
        hi[k] = std::max(hi[k], c.precision[j]);
      }
      for (int j = 1; j < points.size(); ++j) {  // past the implicit start point
        const int k = column(points[j].x());
        dlo[k] = std::min(dlo[k], points[j].y());
        dhi[k] = std::max(dhi[k], points[j].y());
      }
      for (int k = 0; k < columns; ++k) {
        QCOMPARE(dlo[k], lo[k]);
        QCOMPARE(dhi[k], hi[k]);
      }
    }

    // An operating point that decimation dropped is drawn exactly, and the bound still holds.
    const QVector<QPointF> before = series[0]->pointsVector();
    std::size_t dropped = overall.thresholds.size();
    for (std::size_t j = overall.thresholds.size() / 3; j < overall.thresholds.size(); ++j)
      if (!containsPoint(before, QPointF(overall.recall[j], overall.precision[j]))) {
        dropped = j;
        break;
      }
    QVERIFY(dropped < overall.thresholds.size());
    const double t = overall.thresholds[dropped];
    view.setOperatingPoint(t, core::confusionAt(big.scores, big.positive, t));
    QCOMPARE(series[0]->pointsVector(), before);  // the big series is not re-sent
    const QVector<QPointF> after = overallDrawn(view);
    QVERIFY(std::size_t(after.size()) <= bound + 3);
    QVERIFY(containsPoint(after, QPointF(overall.recall[dropped], overall.precision[dropped])));
    QCOMPARE(markerSeries(view)->at(0),
             QPointF(overall.recall[dropped], overall.precision[dropped]));

    // Cheap enough for a slider: a thousand moves over the big curve, each one painted.
    QElapsedTimer timer;
    timer.start();
    core::Confusion counts;
    counts.tp = 1;
    for (int i = 0; i < 1000; ++i) {
      view.setOperatingPoint(overall.thresholds[std::size_t(i) * 150], counts);
      if (i % 100 == 0)
        view.repaint();
    }
    qInfo("1000 operating-point moves on a %zu-point curve: %lld ms", overall.thresholds.size(),
          static_cast<long long>(timer.elapsed()));
    QVERIFY(timer.elapsed() < 1000);
    QCOMPARE(series[0]->pointsVector(), before);
  }

  void savePngWritesTheImageAtomically() {
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    Shown s;
    QVERIFY(s.show());
    s.view.setOperatingPoint(
        s.overall.thresholdAtBestF1,
        core::confusionAt(s.scored.scores, s.scored.positive, s.overall.thresholdAtBestF1));
    QString error;
    const QString path = dir.filePath("pr.png");
    QVERIFY2(s.view.savePng(path, &error), qPrintable(error));
    QImage image(path);
    QCOMPARE(image.size(), s.view.size());
    QVERIFY(distinctColours(image) > 20);
    const QString sized = dir.filePath("pr-900.png");
    QVERIFY2(s.view.savePng(sized, &error, QSize(900, 640)), qPrintable(error));
    image = QImage(sized);
    QCOMPARE(image.size(), QSize(900, 640));
    QVERIFY(distinctColours(image) > 20);
    QCOMPARE(s.view.size(), QSize(820, 620));  // exporting leaves the widget alone
    // Nothing but the two images: no temporary files left behind.
    QCOMPARE(QDir(dir.path()).entryList(QDir::Files | QDir::Hidden).size(), 2);
    // A folder that does not exist: false and a reason naming the file.
    error.clear();
    QVERIFY(!s.view.savePng(dir.filePath("missing/pr.png"), &error));
    QVERIFY2(error.contains("pr.png"), qPrintable(error));
  }

  void imagesOfDifferentCurvesDiffer() {
    ui::PrChartView view;
    view.setCurves({{"good", curveOf(makeScores(2000, 3.0, 0.2, 31))}});
    const QImage good = view.toImage(QSize(640, 480));
    view.setCurves({{"poor", curveOf(makeScores(2000, 0.3, 0.2, 32))}});
    const QImage poor = view.toImage(QSize(640, 480));
    QCOMPARE(good.size(), QSize(640, 480));
    QVERIFY(distinctColours(good) > 20);
    QVERIFY(differingShare(good, poor) > 0.005);
    QCOMPARE(differingShare(poor, view.toImage(QSize(640, 480))), 0.0);  // deterministic
  }

  /// Pictures of the widget and of its export to look at, written at the sizes asked for and
  /// showing the chart (not a blank or clipped picture).
  void screenshotsAreWrittenAtTheirSizes() {
    Shown s;
    QVERIFY(s.show());
    const double t = s.overall.thresholdAtBestF1;
    s.view.setOperatingPoint(t, core::confusionAt(s.scored.scores, s.scored.positive, t));
    const QString dir = qEnvironmentVariableIsSet("PEDUNCLE_SCREENSHOT_DIR")
                            ? qEnvironmentVariable("PEDUNCLE_SCREENSHOT_DIR")
                            : QDir::tempPath();
    QVERIFY(s.view.grab().save(dir + "/prchart-widget.png"));
    QVERIFY(s.view.toImage(QSize(900, 700)).save(dir + "/prchart-export.png"));
    s.view.resize(420, 320);
    QTest::qWait(50);
    QVERIFY(s.view.grab().save(dir + "/prchart-small.png"));
    const QImage exported(dir + "/prchart-export.png"), small(dir + "/prchart-small.png");
    QCOMPARE(exported.size(), QSize(900, 700));
    QCOMPARE(small.size(), QSize(420, 320) * s.view.devicePixelRatioF());
    QVERIFY(distinctColours(exported) > 20);
    QVERIFY(distinctColours(small) > 20);
  }
};

QTEST_MAIN(PrChartViewTest)
#include "PrChartViewTest.moc"
