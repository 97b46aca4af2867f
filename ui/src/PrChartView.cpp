#include "peduncle/ui/PrChartView.h"

#include <QBrush>
#include <QBuffer>
#include <QFile>
#include <QFontMetricsF>
#include <QGraphicsLayout>
#include <QGraphicsLineItem>
#include <QGraphicsRectItem>
#include <QGraphicsScene>
#include <QGraphicsSimpleTextItem>
#include <QMouseEvent>
#include <QPainter>
#include <QPen>
#include <QVBoxLayout>
#include <QtCharts/QChart>
#include <QtCharts/QChartView>
#include <QtCharts/QLegend>
#include <QtCharts/QLineSeries>
#include <QtCharts/QScatterSeries>
#include <QtCharts/QValueAxis>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "peduncle/core/base/AtomicFile.h"
#include "peduncle/plot/PrChart.h"

QT_CHARTS_USE_NAMESPACE

namespace peduncle::ui {

namespace {

/// Both axes show 0..1 with a little room, so lines along precision 1 or recall 1 are not
/// half hidden by the plot's edge.
constexpr double kAxisMin = -0.02;
constexpr double kAxisMax = 1.02;
constexpr double kAxisSpan = kAxisMax - kAxisMin;
/// Marker index: no marker at all; -1 is the curve's start point (recall 0, precision 1).
constexpr long kNoMarker = -2;
/// How far outside the plot area (in pixels) a click still picks a point.
constexpr double kPickMargin = 10;

QColor colourOf(std::size_t index) {
  const auto c = plot::seriesColour(index);
  return QColor(c[0], c[1], c[2]);
}

/// M4 decimation over recall columns: recall never decreases along the curve, so each column
/// is one run of consecutive points; keeping a run's first, last, lowest and highest point (in
/// curve order) draws the same pixels as the whole run while the columns are no wider than a
/// pixel or two. At most `maxPoints` indices, increasing; every index when the curve is small.
std::vector<std::size_t> decimate(const core::PrCurve& curve, std::size_t maxPoints) {
  const std::size_t n = std::min(curve.recall.size(), curve.precision.size());
  std::vector<std::size_t> kept;
  if (n <= maxPoints) {
    kept.resize(n);
    for (std::size_t i = 0; i < n; ++i)
      kept[i] = i;
    return kept;
  }
  const long columns = static_cast<long>(std::max<std::size_t>(1, maxPoints / 4));
  auto columnOf = [columns](double recall) {
    return std::clamp(static_cast<long>(std::floor(recall * double(columns))), 0L, columns - 1);
  };
  kept.reserve(maxPoints);
  std::size_t first = 0;
  while (first < n) {
    const long column = columnOf(curve.recall[first]);
    std::size_t last = first, low = first, high = first;
    while (last + 1 < n && columnOf(curve.recall[last + 1]) == column) {
      ++last;
      if (curve.precision[last] < curve.precision[low])
        low = last;
      if (curve.precision[last] > curve.precision[high])
        high = last;
    }
    std::size_t run[] = {first, low, high, last};
    std::sort(std::begin(run), std::end(run));
    for (std::size_t index : run)
      if (kept.empty() || kept.back() != index)
        kept.push_back(index);
    first = last + 1;
  }
  return kept;
}

/// The drawn points: the implicit (recall 0, precision 1) start, then the kept points.
QVector<QPointF> drawnPoints(const core::PrCurve& curve, const std::vector<std::size_t>& kept) {
  QVector<QPointF> points;
  if (kept.empty())
    return points;
  points.reserve(static_cast<int>(kept.size()) + 2);
  points.append(QPointF(0.0, 1.0));
  for (std::size_t index : kept)
    points.append(QPointF(curve.recall[index], curve.precision[index]));
  return points;
}

QValueAxis* makeAxis(const QString& title) {
  auto* axis = new QValueAxis;
  axis->setTitleText(title);
  axis->setRange(kAxisMin, kAxisMax);
  axis->setTickType(QValueAxis::TicksDynamic);
  axis->setTickAnchor(0.0);
  axis->setTickInterval(0.2);
  axis->setMinorTickCount(1);
  axis->setLabelFormat("%.1f");
  axis->setMinorGridLineColor(QColor(240, 240, 240));
  return axis;
}

QPen curvePen(std::size_t index) {
  QPen pen(colourOf(index), index == 0 ? 3.2 : 1.8);  // the overall curve stands out
  pen.setCapStyle(Qt::RoundCap);
  pen.setJoinStyle(Qt::RoundJoin);
  return pen;
}

QString operatingPointText(double threshold, const core::Confusion& counts) {
  return QString("precision %1  recall %2\nF1 %3  threshold %4\nTP %5  FP %6  FN %7")
      .arg(QString::number(counts.precision(), 'f', 3), QString::number(counts.recall(), 'f', 3),
           QString::number(counts.f1(), 'f', 3), QString::number(threshold, 'g', 4),
           QString::number(counts.tp), QString::number(counts.fp), QString::number(counts.fn));
}

}  // namespace

PrChartView::PrChartView(QWidget* parent) : QWidget(parent) {
  m_view = new QChartView(this);
  m_view->setRenderHint(QPainter::Antialiasing);
  m_view->setFrameShape(QFrame::NoFrame);
  m_view->viewport()->setCursor(Qt::CrossCursor);
  m_view->viewport()->installEventFilter(this);
  m_view->setToolTip(tr("Click or drag on the chart to pick a threshold on the overall curve"));
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(0, 0, 0, 0);
  layout->addWidget(m_view);
  setMinimumSize(320, 260);
  clear();
}

PrChartView::~PrChartView() = default;

void PrChartView::setCurves(const std::vector<Curve>& curves) {
  m_overall = curves.empty() ? core::PrCurve{} : curves.front().curve;
  m_overallKept = decimate(m_overall, kMaxDrawnPoints);
  m_drawn.clear();
  m_names.clear();
  m_legend.clear();
  for (std::size_t i = 0; i < curves.size(); ++i) {
    const core::PrCurve& c = curves[i].curve;
    m_drawn.push_back(drawnPoints(c, i == 0 ? m_overallKept : decimate(c, kMaxDrawnPoints)));
    m_names.append(curves[i].name);
    m_legend.append(QString::fromStdString(plot::prLegendText(curves[i].name.toStdString(), c)));
  }
  m_markerIndex = kNoMarker;
  m_markerText.clear();
  m_lastPicked = kNoMarker;

  m_parts = buildChart();
  connect(m_parts.chart, &QChart::plotAreaChanged, this, [this] { placeLabel(m_parts); });
  connect(m_parts.chart, &QGraphicsWidget::geometryChanged, this, [this] { placeLegend(m_parts); });
  QChart* old = m_view->chart();
  m_view->setChart(m_parts.chart);  // the view owns the new chart and lets go of the old one
  delete old;
  placeLegend(m_parts);
}

void PrChartView::clear() {
  setCurves({});
}

PrChartView::Parts PrChartView::buildChart() const {
  Parts p;
  p.chart = new QChart;
  p.chart->setAnimationOptions(QChart::NoAnimation);
  p.chart->setBackgroundRoundness(0);
  // Fill the view edge to edge (no grey frame), and shrink with it: Qt's minimum size for a
  // chart with axis titles and a legend margin is wider than a side panel can be.
  p.chart->layout()->setContentsMargins(0, 0, 0, 0);
  p.chart->setMinimumSize(0, 0);
  p.chart->setMargins(QMargins(6, 8, 10, 6));
  // Qt's legend elides entries long before space runs out and reads them as HTML (runs of
  // spaces collapse); ours lays plain text out in columns below the plot (placeLegend).
  p.chart->legend()->setVisible(false);
  QValueAxis* x = makeAxis(tr("Recall"));
  QValueAxis* y = makeAxis(tr("Precision"));
  p.chart->addAxis(x, Qt::AlignBottom);
  p.chart->addAxis(y, Qt::AlignLeft);

  for (std::size_t i = 0; i < m_drawn.size(); ++i) {
    auto* series = new QLineSeries;
    series->setName(m_legend[static_cast<int>(i)]);
    const QPen pen = curvePen(i);
    series->setPen(pen);
    series->replace(m_drawn[i]);
    p.chart->addSeries(series);
    series->attachAxis(x);
    series->attachAxis(y);
    if (i == 0)
      p.overall = series;
  }
  if (p.overall) {
    // The overall curve through an operating point that decimation dropped: drawn over the
    // decimated line between that point's kept neighbours (a pixel or two away at most), so
    // moving the marker never re-sends the whole curve.
    p.patch = new QLineSeries;
    p.patch->setObjectName("operatingPointPatch");
    p.patch->setPen(curvePen(0));
    p.patch->replace(patchPoints());
    p.chart->addSeries(p.patch);
    p.patch->attachAxis(x);
    p.patch->attachAxis(y);
  }

  p.marker = new QScatterSeries;
  p.marker->setName(tr("operating point"));
  p.marker->setMarkerShape(QScatterSeries::MarkerShapeCircle);
  p.marker->setMarkerSize(13);
  p.marker->setColor(QColor(20, 20, 20));
  p.marker->setBorderColor(Qt::white);
  if (m_markerIndex != kNoMarker)
    p.marker->append(markerPoint());
  p.chart->addSeries(p.marker);
  p.marker->attachAxis(x);
  p.marker->attachAxis(y);

  p.labelBox = new QGraphicsRectItem(p.chart);
  p.labelBox->setBrush(QColor(255, 255, 255, 235));
  p.labelBox->setPen(QPen(QColor(150, 150, 150), 1));
  p.labelBox->setZValue(1000);
  p.label = new QGraphicsSimpleTextItem(p.labelBox);
  p.label->setText(m_markerText);
  p.labelBox->setVisible(m_markerIndex != kNoMarker);

  const QFont font = p.chart->legend()->font();
  for (int i = 0; i < m_legend.size(); ++i) {
    auto* sample = new QGraphicsLineItem(p.chart);
    sample->setPen(curvePen(static_cast<std::size_t>(i)));
    auto* text = new QGraphicsSimpleTextItem(m_legend[i], p.chart);
    text->setFont(font);
    p.legendSamples.push_back(sample);
    p.legendTexts.push_back(text);
  }
  p.legendMore = new QGraphicsSimpleTextItem(p.chart);
  p.legendMore->setFont(font);
  p.legendMore->setVisible(false);
  return p;
}

void PrChartView::placeLegend(const Parts& parts) const {
  if (!parts.chart)
    return;
  const std::size_t n = parts.legendTexts.size();
  const QSizeF size = parts.chart->size();
  constexpr double side = 8, sampleWidth = 24, sampleGap = 6, columnGap = 22;
  const QFontMetricsF metrics(parts.legendMore->font());
  const double rowHeight = std::ceil(metrics.height()) + 4;
  double textWidth = 0;
  for (const QString& text : m_legend)
    textWidth = std::max(textWidth, metrics.horizontalAdvance(text));
  const double available = std::max(80.0, size.width() - 2 * side);
  // As many equal columns as fit; one column elides the names (never the numbers) if it must.
  textWidth = std::min(textWidth, available - sampleWidth - sampleGap);
  const double columnWidth = sampleWidth + sampleGap + textWidth + columnGap;
  const std::size_t columns =
      std::clamp<std::size_t>(static_cast<std::size_t>((available + columnGap) / columnWidth), 1,
                              std::max<std::size_t>(n, 1));
  std::size_t rows = (n + columns - 1) / columns;
  // At most about a third of the height; the entries that do not fit are counted instead.
  const auto maxRows =
      std::max<std::size_t>(1, static_cast<std::size_t>(size.height() * 0.34 / rowHeight));
  std::size_t shown = n;
  if (rows > maxRows) {
    rows = maxRows;
    shown = std::max<std::size_t>(1, rows * columns - 1);
  }
  const double height = double(rows) * rowHeight;
  const double x0 =
      std::max(side, (size.width() - (double(columns) * columnWidth - columnGap)) / 2);
  const double y0 = size.height() - side - height;
  for (std::size_t i = 0; i < n; ++i) {
    QGraphicsSimpleTextItem* text = parts.legendTexts[i];
    QGraphicsLineItem* sample = parts.legendSamples[i];
    const bool visible = i < shown;
    text->setVisible(visible);
    sample->setVisible(visible);
    if (!visible)
      continue;
    const int k = static_cast<int>(i);
    QString label = m_legend[k];
    if (metrics.horizontalAdvance(label) > textWidth + 0.5) {
      const QString numbers = label.mid(m_names[k].size());
      label = metrics.elidedText(m_names[k], Qt::ElideMiddle,
                                 std::max(0.0, textWidth - metrics.horizontalAdvance(numbers))) +
              numbers;
    }
    text->setText(label);
    const auto row = i / columns;  // legend entries fill rows of `columns`
    const double x = x0 + double(i % columns) * columnWidth;
    const double y = y0 + double(row) * rowHeight;
    sample->setLine(x, y + rowHeight / 2, x + sampleWidth, y + rowHeight / 2);
    text->setPos(x + sampleWidth + sampleGap, y + (rowHeight - text->boundingRect().height()) / 2);
  }
  parts.legendMore->setVisible(shown < n);
  if (shown < n) {
    parts.legendMore->setText(tr("+ %1 more").arg(n - shown));
    const auto row = shown / columns;
    parts.legendMore->setPos(x0 + double(shown % columns) * columnWidth + sampleWidth + sampleGap,
                             y0 + double(row) * rowHeight);
  }
  const QMargins margins(6, 8, 10, n ? static_cast<int>(std::ceil(height + side + 6)) : 6);
  if (parts.chart->margins() != margins)
    parts.chart->setMargins(margins);
}

QPointF PrChartView::markerPoint() const {
  if (m_markerIndex < 0)
    return QPointF(0.0, 1.0);
  const auto k = static_cast<std::size_t>(m_markerIndex);
  return QPointF(m_overall.recall[k], m_overall.precision[k]);
}

void PrChartView::placeLabel(const Parts& parts) const {
  if (!parts.chart || m_markerIndex == kNoMarker)
    return;
  constexpr double pad = 5, gap = 14;
  const QRectF text = parts.label->boundingRect();
  const double w = text.width() + 2 * pad, h = text.height() + 2 * pad;
  const QRectF plot = parts.chart->plotArea();
  const QPointF at = parts.chart->mapToPosition(markerPoint(), parts.marker);
  // Up and to the right of the marker, flipped to stay inside the plot.
  double x = at.x() + gap, y = at.y() - gap - h;
  if (x + w > plot.right())
    x = at.x() - gap - w;
  if (y < plot.top())
    y = at.y() + gap;
  x = std::clamp(x, plot.left(), std::max(plot.left(), plot.right() - w));
  y = std::clamp(y, plot.top(), std::max(plot.top(), plot.bottom() - h));
  parts.labelBox->setRect(0, 0, w, h);
  parts.labelBox->setPos(x, y);
  parts.label->setPos(pad, pad);
}

bool PrChartView::isExtraPoint(long index) const {
  return index >= 0 && !std::binary_search(m_overallKept.begin(), m_overallKept.end(),
                                           static_cast<std::size_t>(index));
}

QVector<QPointF> PrChartView::patchPoints() const {
  if (m_drawn.empty() || !isExtraPoint(m_markerIndex))
    return {};
  const QVector<QPointF>& base = m_drawn.front();
  const auto at = std::lower_bound(m_overallKept.begin(), m_overallKept.end(),
                                   static_cast<std::size_t>(m_markerIndex));
  const int next = 1 + static_cast<int>(at - m_overallKept.begin());  // past the start point
  QVector<QPointF> points = {base[next - 1], markerPoint()};
  if (next < base.size())
    points.append(base[next]);
  return points;
}

long PrChartView::indexAtThreshold(double threshold) const {
  // Thresholds decrease: the points with threshold >= `threshold` are a prefix.
  const auto& t = m_overall.thresholds;
  const auto end = std::partition_point(t.begin(), t.end(),
                                        [threshold](double value) { return value >= threshold; });
  return static_cast<long>(end - t.begin()) - 1;
}

long PrChartView::nearestIndex(double recall, double precision) const {
  const std::size_t n = std::min(m_overall.recall.size(), m_overall.precision.size());
  long best = -1;
  double bestDistance = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < n; ++i) {
    const double dr = (m_overall.recall[i] - recall) / kAxisSpan;
    const double dp = (m_overall.precision[i] - precision) / kAxisSpan;
    const double d = dr * dr + dp * dp;
    if (d < bestDistance) {
      bestDistance = d;
      best = static_cast<long>(i);
    }
  }
  return best;
}

void PrChartView::setOperatingPoint(double threshold, const core::Confusion& counts) {
  m_threshold = threshold;
  const long previous = m_markerIndex;
  m_markerIndex = m_overall.thresholds.empty() ? kNoMarker : indexAtThreshold(threshold);
  m_markerText = m_markerIndex == kNoMarker ? QString() : operatingPointText(threshold, counts);
  // Only small series move: the marker, and the detour through a point decimation dropped.
  if (m_parts.patch && previous != m_markerIndex &&
      (isExtraPoint(previous) || isExtraPoint(m_markerIndex)))
    m_parts.patch->replace(patchPoints());
  if (m_markerIndex == kNoMarker) {
    m_parts.marker->clear();
    m_parts.labelBox->setVisible(false);
    return;
  }
  m_parts.marker->replace(QVector<QPointF>{markerPoint()});
  m_parts.label->setText(m_markerText);
  m_parts.labelBox->setVisible(true);
  placeLabel(m_parts);
}

QStringList PrChartView::legendTexts() const {
  QStringList texts;
  for (const QGraphicsSimpleTextItem* text : m_parts.legendTexts)
    if (text->isVisible())
      texts.append(text->text());
  return texts;
}

QString PrChartView::markerText() const {
  return m_markerText;
}

QPoint PrChartView::positionOfThreshold(double threshold) const {
  if (!m_parts.overall || m_overall.thresholds.empty())
    return QPoint(-1, -1);
  if (QGraphicsLayout* layout = m_parts.chart->layout(); layout && !layout->isActivated())
    layout->activate();
  const long k = indexAtThreshold(threshold);
  const QPointF value = k < 0 ? QPointF(0.0, 1.0)
                              : QPointF(m_overall.recall[static_cast<std::size_t>(k)],
                                        m_overall.precision[static_cast<std::size_t>(k)]);
  const QPointF inChart = m_parts.chart->mapToPosition(value, m_parts.overall);
  const QPoint inViewport = m_view->mapFromScene(m_parts.chart->mapToScene(inChart));
  return m_view->viewport()->mapTo(this, inViewport);
}

void PrChartView::pickAt(const QPoint& viewportPos, bool always) {
  if (!m_parts.overall || m_overall.thresholds.empty())
    return;
  if (QGraphicsLayout* layout = m_parts.chart->layout(); layout && !layout->isActivated())
    layout->activate();
  const QPointF inChart = m_parts.chart->mapFromScene(m_view->mapToScene(viewportPos));
  const QRectF plot =
      m_parts.chart->plotArea().adjusted(-kPickMargin, -kPickMargin, kPickMargin, kPickMargin);
  if (!plot.contains(inChart))
    return;
  const QPointF value = m_parts.chart->mapToValue(inChart, m_parts.overall);
  const long k = nearestIndex(value.x(), value.y());
  if (k < 0 || (!always && k == m_lastPicked))
    return;
  m_lastPicked = k;
  emit thresholdPicked(m_overall.thresholds[static_cast<std::size_t>(k)]);
}

bool PrChartView::eventFilter(QObject* watched, QEvent* event) {
  if (watched == m_view->viewport()) {
    if (event->type() == QEvent::MouseButtonPress) {
      auto* mouse = static_cast<QMouseEvent*>(event);
      if (mouse->button() == Qt::LeftButton) {
        pickAt(mouse->pos(), true);
        return true;
      }
    } else if (event->type() == QEvent::MouseMove) {
      auto* mouse = static_cast<QMouseEvent*>(event);
      if (mouse->buttons() & Qt::LeftButton) {
        pickAt(mouse->pos(), false);
        return true;
      }
    }
  }
  return QWidget::eventFilter(watched, event);
}

QImage PrChartView::toImage(const QSize& size) const {
  QImage image(size, QImage::Format_ARGB32_Premultiplied);
  image.fill(Qt::white);
  if (size.isEmpty())
    return image;
  QGraphicsScene scene;
  const Parts parts = buildChart();
  scene.addItem(parts.chart);  // the scene deletes the chart
  parts.chart->setPos(0, 0);
  parts.chart->resize(QSizeF(size));
  placeLegend(parts);  // sets the margins the legend needs, so lay out after it
  if (QGraphicsLayout* layout = parts.chart->layout())
    layout->activate();
  placeLabel(parts);
  QPainter painter(&image);
  painter.setRenderHint(QPainter::Antialiasing);
  painter.setRenderHint(QPainter::TextAntialiasing);
  const QRectF area(QPointF(0, 0), QSizeF(size));
  scene.render(&painter, area, area);
  painter.end();
  return image;
}

bool PrChartView::savePng(const QString& path, QString* error, const QSize& size) const {
  const QImage image = toImage(size.isEmpty() ? this->size() : size);
  QByteArray bytes;
  QBuffer buffer(&bytes);
  buffer.open(QIODevice::WriteOnly);
  if (image.isNull() || !image.save(&buffer, "PNG")) {
    if (error)
      *error = tr("%1: cannot encode the PNG image").arg(path);
    return false;
  }
  const core::Status status = core::writeFileAtomically(
      QFile::encodeName(path).toStdString(),
      std::string(bytes.constData(), static_cast<std::size_t>(bytes.size())));
  if (!status) {
    if (error)
      *error = QString::fromStdString(status.error().message());
    return false;
  }
  return true;
}

}  // namespace peduncle::ui
