#include "peduncle/ui/PlotRenderer.h"

#include <unistd.h>
#include <QBuffer>
#include <QCoreApplication>
#include <QDir>
#include <QFile>
#include <QFontMetrics>
#include <QGuiApplication>
#include <QImage>
#include <QPainter>
#include <QPainterPath>

#include <cmath>
#include <memory>

#include "peduncle/core/AtomicFile.h"

namespace peduncle::ui {

namespace {

/// Painting text needs a QGuiApplication; command-line tools have none, so make an offscreen
/// one on first use (it lives until the process ends).
void ensureGuiApplication() {
  if (QCoreApplication::instance())
    return;
  static int argc = 1;
  static char name[] = "peduncle";
  static char* argv[] = {name, nullptr};
  if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM"))
    qputenv("QT_QPA_PLATFORM", "offscreen");
  if (qEnvironmentVariableIsEmpty("XDG_RUNTIME_DIR")) {
    // Qt warns without one; a private folder of our own keeps stderr clean.
    const QByteArray dir =
        QDir::tempPath().toUtf8() + "/peduncle-runtime-" + QByteArray::number(getuid());
    QDir().mkpath(QString::fromUtf8(dir));
    QFile::setPermissions(QString::fromUtf8(dir),
                          QFileDevice::ReadOwner | QFileDevice::WriteOwner | QFileDevice::ExeOwner);
    qputenv("XDG_RUNTIME_DIR", dir);
  }
  static std::unique_ptr<QGuiApplication> app(new QGuiApplication(argc, argv));
}

core::Status savePng(const std::string& path, const QImage& image) {
  QByteArray bytes;
  QBuffer buffer(&bytes);
  buffer.open(QIODevice::WriteOnly);
  if (!image.save(&buffer, "PNG"))
    return core::Error{path, "cannot encode the PNG image"};
  return core::writeFileAtomically(
      path, std::string(bytes.constData(), static_cast<std::size_t>(bytes.size())));
}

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
  ensureGuiApplication();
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
  return savePng(path, image);
}

core::Status renderHeatmaps(const std::string& path, const std::vector<HeatmapSpec>& maps) {
  ensureGuiApplication();
  const int cell = 50, left = 120, top = 70, gap = 110, minPanel = 200;
  auto panelWidth = [&](const HeatmapSpec& m) {
    const int cols = m.values.empty() ? 0 : static_cast<int>(m.values.front().size());
    return std::max(cols * cell, minPanel);
  };
  int width = left, height = 0;
  for (const auto& m : maps) {
    width += panelWidth(m) + gap;
    height = std::max(height, top + static_cast<int>(m.values.size()) * cell + 70);
  }
  width = std::max(width, 400);
  QImage image(width, height, QImage::Format_RGB32);
  image.fill(Qt::white);
  QPainter p(&image);
  p.setRenderHint(QPainter::Antialiasing);
  QFont font = p.font();
  font.setPixelSize(12);
  p.setFont(font);
  int x0 = left;
  for (const auto& m : maps) {
    const int rows = static_cast<int>(m.values.size());
    const int cols = rows ? static_cast<int>(m.values.front().size()) : 0;
    const int panel = panelWidth(m);
    QFont bold = font;
    bold.setBold(true);
    bold.setPixelSize(14);
    p.setFont(bold);
    p.setPen(Qt::black);
    p.drawText(QRect(x0 - 40, 12, panel + 80, 22), Qt::AlignHCenter,
               QString::fromStdString(m.title));
    p.setFont(font);
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < cols; ++c) {
        const double v = m.values[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)];
        const QRect rect(x0 + c * cell, top + (rows - 1 - r) * cell, cell, cell);
        if (std::isnan(v)) {
          p.fillRect(rect, QColor(235, 235, 235));
        } else {
          const double t = m.hi > m.lo ? std::clamp((v - m.lo) / (m.hi - m.lo), 0.0, 1.0) : 0.5;
          // Dark blue -> green -> yellow, readable in greyscale.
          const QColor colour = QColor::fromHsvF(0.66 - 0.5 * t, 0.85, 0.35 + 0.6 * t);
          p.fillRect(rect, colour);
          p.setPen(t > 0.6 ? Qt::black : Qt::white);
          p.drawText(rect, Qt::AlignCenter, QString::number(v, 'f', 3));
        }
        if (r == m.bestRow && c == m.bestCol) {
          p.setPen(QPen(Qt::red, 3));
          p.setBrush(Qt::NoBrush);
          p.drawRect(rect.adjusted(1, 1, -2, -2));
        }
      }
    }
    p.setPen(Qt::black);
    for (int c = 0; c < cols && c < static_cast<int>(m.xTicks.size()); ++c)
      p.drawText(QRect(x0 + c * cell, top + rows * cell + 4, cell, 18), Qt::AlignHCenter,
                 QString::fromStdString(m.xTicks[static_cast<std::size_t>(c)]));
    for (int r = 0; r < rows && r < static_cast<int>(m.yTicks.size()); ++r)
      p.drawText(QRect(x0 - 60, top + (rows - 1 - r) * cell, 56, cell),
                 Qt::AlignRight | Qt::AlignVCenter,
                 QString::fromStdString(m.yTicks[static_cast<std::size_t>(r)]));
    p.drawText(QRect(x0, top + rows * cell + 24, std::max(cols * cell, 60), 20), Qt::AlignHCenter,
               QString::fromStdString(m.xLabel));
    p.save();
    p.translate(x0 - 80, top + rows * cell / 2);
    p.rotate(-90);
    p.drawText(QRect(-rows * cell / 2 - 40, -10, rows * cell + 80, 20), Qt::AlignHCenter,
               QString::fromStdString(m.yLabel));
    p.restore();
    x0 += panel + gap;
  }
  p.end();
  return savePng(path, image);
}

}  // namespace peduncle::ui
