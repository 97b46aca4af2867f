#include "peduncle/plot/PrChart.h"

#include <QFont>
#include <QFontMetrics>
#include <QImage>
#include <QPainter>
#include <QPainterPath>

#include <algorithm>

#include "PngImage.h"

namespace peduncle::plot {

namespace {

QColor colourOf(std::size_t i) {
  const auto c = seriesColour(i);
  return QColor(c[0], c[1], c[2]);
}

}  // namespace

std::array<int, 3> seriesColour(std::size_t index) {
  static const std::array<int, 3> palette[] = {
      {31, 119, 180}, {214, 39, 40},   {44, 160, 44},   {255, 127, 14}, {148, 103, 189},
      {140, 86, 75},  {227, 119, 194}, {127, 127, 127}, {188, 189, 34}, {23, 190, 207}};
  return palette[index % (sizeof(palette) / sizeof(palette[0]))];
}

std::string prLegendText(const std::string& name, const core::PrCurve& curve) {
  // One pass, so a '%' in the name is never taken for a placeholder.
  return QString("%1  AUC %2  AP %3")
      .arg(QString::fromStdString(name), QString::number(curve.aucPr, 'f', 3),
           QString::number(curve.averagePrecision, 'f', 3))
      .toStdString();
}

core::Status renderPrChart(const std::string& path, const std::string& title,
                           const std::vector<PrSeries>& series, int width, int height) {
  detail::ensureGuiApplication();
  QImage image(width, height, QImage::Format_RGB32);
  image.fill(Qt::white);
  QPainter p(&image);
  p.setRenderHint(QPainter::Antialiasing);
  const QRectF plot(80, 60, width - 110, height - 130);
  QFont font = p.font();
  font.setPixelSize(14);
  p.setFont(font);
  // Grid and axes.
  p.setPen(QPen(QColor(225, 225, 225), 1));
  for (int k = 0; k <= 10; ++k) {
    const double fx = plot.left() + plot.width() * k / 10.0;
    const double fy = plot.bottom() - plot.height() * k / 10.0;
    p.drawLine(QPointF(fx, plot.top()), QPointF(fx, plot.bottom()));
    p.drawLine(QPointF(plot.left(), fy), QPointF(plot.right(), fy));
  }
  p.setPen(QPen(Qt::black, 1.5));
  p.drawRect(plot);
  for (int k = 0; k <= 10; k += 2) {
    const QString t = QString::number(k / 10.0, 'f', 1);
    p.drawText(QRectF(plot.left() + plot.width() * k / 10.0 - 20, plot.bottom() + 6, 40, 20),
               Qt::AlignHCenter | Qt::AlignTop, t);
    p.drawText(QRectF(plot.left() - 50, plot.bottom() - plot.height() * k / 10.0 - 10, 42, 20),
               Qt::AlignRight | Qt::AlignVCenter, t);
  }
  p.drawText(QRectF(plot.left(), plot.bottom() + 28, plot.width(), 24), Qt::AlignHCenter, "Recall");
  p.save();
  p.translate(22, plot.center().y());
  p.rotate(-90);
  p.drawText(QRectF(-plot.height() / 2, -12, plot.height(), 24), Qt::AlignHCenter, "Precision");
  p.restore();
  QFont titleFont = font;
  titleFont.setPixelSize(18);
  titleFont.setBold(true);
  p.setFont(titleFont);
  p.drawText(QRectF(0, 14, width, 30), Qt::AlignHCenter, QString::fromStdString(title));
  p.setFont(font);

  auto toScreen = [&](double recall, double precision) {
    return QPointF(plot.left() + plot.width() * recall, plot.bottom() - plot.height() * precision);
  };
  // Curves: step from (0, 1) through every threshold, as the AP integral sees them.
  for (std::size_t s = 0; s < series.size(); ++s) {
    const core::PrCurve* c = series[s].curve;
    if (!c)
      continue;
    QPainterPath path2;
    path2.moveTo(toScreen(0.0, 1.0));
    for (std::size_t j = 0; j < c->recall.size(); ++j)
      path2.lineTo(toScreen(c->recall[j], c->precision[j]));
    p.setPen(QPen(colourOf(s), 2.2));
    p.drawPath(path2);
  }
  // Legend with AUC (trapezoidal) and AP, sized to its longest line.
  std::vector<QString> texts;
  for (const auto& entry : series) {
    const core::PrCurve* c = entry.curve;
    texts.push_back(c ? QString::fromStdString(prLegendText(entry.name, *c)) +
                            QString("  (%1 pts, %2 peduncle)").arg(c->points).arg(c->positives)
                      : QString::fromStdString(entry.name));
  }
  int textWidth = 0;
  const QFontMetrics metrics(font);
  for (const auto& t : texts)
    textWidth = std::max(textWidth, metrics.horizontalAdvance(t));
  const double lx = plot.left() + 14, ly0 = plot.bottom() - 22.0 * double(series.size()) - 8;
  p.setPen(Qt::NoPen);
  p.setBrush(QColor(255, 255, 255, 230));
  p.drawRect(QRectF(lx - 6, ly0 - 6, textWidth + 52, 22.0 * double(series.size()) + 10));
  for (std::size_t s = 0; s < series.size(); ++s) {
    const double y = ly0 + 22.0 * double(s);
    p.setPen(QPen(colourOf(s), 3));
    p.drawLine(QPointF(lx, y + 9), QPointF(lx + 26, y + 9));
    p.setPen(Qt::black);
    p.drawText(QRectF(lx + 34, y, textWidth + 10, 20), Qt::AlignLeft | Qt::AlignVCenter, texts[s]);
  }
  p.end();
  return detail::savePng(path, image);
}

}  // namespace peduncle::plot
