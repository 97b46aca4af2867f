#pragma once

#include <QImage>
#include <QPoint>
#include <QPointF>
#include <QSize>
#include <QString>
#include <QStringList>
#include <QVector>
#include <QWidget>
#include <QtCharts/QChartGlobal>

#include <cstddef>
#include <vector>

#include "peduncle/core/eval/Evaluate.h"

QT_CHARTS_BEGIN_NAMESPACE
class QChart;
class QChartView;
class QLineSeries;
class QScatterSeries;
QT_CHARTS_END_NAMESPACE
class QGraphicsLineItem;
class QGraphicsRectItem;
class QGraphicsSimpleTextItem;

namespace peduncle::ui {

/// Precision-recall curves in a Qt Charts view (recall on x, precision on y), with an
/// operating-point marker on the overall curve that follows a threshold and reports the counts
/// at it. Clicking the plot picks the threshold of the nearest point of the overall curve.
/// Curves are drawn decimated (at most kMaxDrawnPoints points per series plus the start point,
/// the shape, the end points and the operating point kept exact); picking uses every point.
class PrChartView : public QWidget {
  Q_OBJECT
 public:
  struct Curve {
    QString name;
    core::PrCurve curve;
  };
  /// Upper bound on the points of one drawn curve, besides its (recall 0, precision 1) start.
  static constexpr std::size_t kMaxDrawnPoints = 2000;

  explicit PrChartView(QWidget* parent = nullptr);
  ~PrChartView() override;

  /// Replaces the curves; the first is the overall one (drawn thicker), the rest per group
  /// (colour, trip, cloud). Legend entries: "<name>  AUC 0.812  AP 0.790". Axes: recall 0..1 (x),
  /// precision 0..1 (y). The marker is hidden until the next setOperatingPoint: counts belong
  /// to one set of curves.
  void setCurves(const std::vector<Curve>& curves);
  void clear();
  /// Moves the operating-point marker on the overall curve to `threshold` and shows precision,
  /// recall, F1 and threshold next to it, from `counts` (the caller computes them with core so
  /// they are exact). The marker sits on the curve point that "score >= threshold" gives: the
  /// one with the smallest threshold not below `threshold`. Cheap: fit for a moving slider.
  void setOperatingPoint(double threshold, const core::Confusion& counts);
  /// The threshold last given to setOperatingPoint (0 before the first call).
  double threshold() const { return m_threshold; }
  /// Legend texts as shown (for tests). The legend lays them out in columns below the plot;
  /// entries that would push it past about a third of the chart's height are counted as
  /// "+ N more" instead, and a column too narrow for an entry elides the name, not the numbers.
  QStringList legendTexts() const;
  /// The marker's label as shown, empty while the marker is hidden (for tests).
  QString markerText() const;
  /// The widget position of the overall curve's point for `threshold`, where setOperatingPoint
  /// puts the marker (a threshold of the curve gives its own point; tests click there);
  /// (-1, -1) without curves.
  QPoint positionOfThreshold(double threshold) const;
  /// The chart as it would look at `size` (for PNG export); the widget itself is not resized.
  QImage toImage(const QSize& size) const;
  /// Writes toImage(size) as PNG, atomically (temporary file + rename); an empty size means the
  /// widget's. On failure returns false and, when `error` is given, says why.
  bool savePng(const QString& path, QString* error, const QSize& size = QSize()) const;

 signals:
  /// The user clicked on/near the chart: the threshold of the overall curve's point nearest the
  /// click (in recall/precision space). The marker moves when the owner calls setOperatingPoint.
  void thresholdPicked(double threshold);

 protected:
  bool eventFilter(QObject* watched, QEvent* event) override;

 private:
  /// What a chart shows, built the same way for the widget and for toImage.
  struct Parts {
    QtCharts::QChart* chart = nullptr;
    QtCharts::QLineSeries* overall = nullptr;
    QtCharts::QLineSeries* patch = nullptr;
    QtCharts::QScatterSeries* marker = nullptr;
    QGraphicsRectItem* labelBox = nullptr;
    QGraphicsSimpleTextItem* label = nullptr;
    std::vector<QGraphicsLineItem*> legendSamples;
    std::vector<QGraphicsSimpleTextItem*> legendTexts;
    QGraphicsSimpleTextItem* legendMore = nullptr;  ///< "+ N more" when they do not all fit
  };
  Parts buildChart() const;
  void placeLabel(const Parts& parts) const;
  /// Lays the legend out in columns below the plot and reserves room for it.
  void placeLegend(const Parts& parts) const;
  QPointF markerPoint() const;
  /// True for a marker on a point of the overall curve that decimation dropped.
  bool isExtraPoint(long index) const;
  /// The detour of the overall curve through a dropped operating point: its kept neighbours
  /// and the point; empty when the operating point is drawn anyway.
  QVector<QPointF> patchPoints() const;
  /// Index into the overall curve of the operating point for `threshold`: the last point whose
  /// threshold is >= `threshold`; -1 is the implicit (recall 0, precision 1) start, above every
  /// threshold.
  long indexAtThreshold(double threshold) const;
  /// Index of the overall curve's point nearest to (recall, precision), -1 without points.
  long nearestIndex(double recall, double precision) const;
  /// Emits thresholdPicked for the point nearest to a click; `always` false (a drag) skips
  /// the point picked last.
  void pickAt(const QPoint& viewportPos, bool always);

  QtCharts::QChartView* m_view = nullptr;
  Parts m_parts;
  core::PrCurve m_overall;                 ///< the first curve, every point (picking, marker)
  std::vector<std::size_t> m_overallKept;  ///< its decimated indices, increasing
  std::vector<QVector<QPointF>> m_drawn;   ///< every curve's drawn points, start point included
  QStringList m_names;
  QStringList m_legend;
  double m_threshold = 0;
  long m_markerIndex = -2;  ///< -2: no marker
  long m_lastPicked = -2;
  QString m_markerText;
};

}  // namespace peduncle::ui
