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
#include <sstream>

#include "peduncle/core/base/AtomicFile.h"
#include "peduncle/ui/HeatmapPainter.h"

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
    return core::Error{path, "cannot encode the PNG image", core::ErrorKind::Internal};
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
  const int cell = 50, gap = 110, minPanel = 200;
  const QMargins margins = heatmapMargins();
  const int left = margins.left() + 28, top = margins.top() + 14;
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
  QImage image(width, std::max(height, 1), QImage::Format_RGB32);
  image.fill(Qt::white);
  QPainter p(&image);
  p.setRenderHint(QPainter::Antialiasing);
  int x0 = left;
  for (const auto& m : maps) {
    HeatmapGeometry g;
    g.rows = static_cast<int>(m.values.size());
    g.cols = g.rows ? static_cast<int>(m.values.front().size()) : 0;
    g.grid = QRect(x0, top, g.cols * cell, g.rows * cell);
    paintHeatmap(p, m, g);
    x0 += panelWidth(m) + gap;
  }
  p.end();
  return savePng(path, image);
}

namespace {

std::string log2Label(double v) {
  const double l = std::log2(v);
  std::ostringstream s;
  s.precision(3);
  s << l;
  return s.str();
}

}  // namespace

HeatmapSpec tuneHeatmapSpec(const core::TuneHeatmapLayout& layout, const std::vector<double>& means,
                            double lo, double hi, std::ptrdiff_t best) {
  HeatmapSpec m;
  const bool linear = layout.kernel == core::Kernel::Linear;
  m.title = std::string(core::kernelName(layout.kernel)) +
            (layout.kernel == core::Kernel::Poly ? " (degree " + std::to_string(layout.degree) + ")"
                                                 : "") +
            ": mean validation AUC";
  m.xLabel = "log2 C";
  m.yLabel = linear ? "(no gamma)" : "log2 gamma";
  for (double C : layout.Cs)
    m.xTicks.push_back(log2Label(C));
  for (double g : layout.gammas)
    m.yTicks.push_back(linear ? "" : log2Label(g));
  m.values.assign(layout.gammas.size(), std::vector<double>(layout.Cs.size(), std::nan("")));
  m.lo = lo;
  m.hi = hi;
  for (std::size_t r = 0; r < layout.cell.size(); ++r)
    for (std::size_t c = 0; c < layout.cell[r].size(); ++c) {
      const std::ptrdiff_t index = layout.cell[r][c];
      if (index < 0 || static_cast<std::size_t>(index) >= means.size())
        continue;
      m.values[r][c] = means[static_cast<std::size_t>(index)];
      if (index == best) {
        m.bestRow = static_cast<int>(r);
        m.bestCol = static_cast<int>(c);
      }
    }
  return m;
}

core::Status renderTuneHeatmaps(const std::string& path, const std::vector<core::TuneCell>& cells,
                                const std::vector<core::TuneRow>& rows,
                                const core::TuneCell& best) {
  const auto means = core::meanAucPerCell(cells, rows);
  double lo = 1, hi = 0;
  for (double m : means)
    if (!std::isnan(m)) {
      lo = std::min(lo, m);
      hi = std::max(hi, m);
    }
  std::ptrdiff_t bestIndex = -1;
  for (std::size_t c = 0; c < cells.size() && bestIndex < 0; ++c)
    if (cells[c] == best)
      bestIndex = static_cast<std::ptrdiff_t>(c);
  std::vector<HeatmapSpec> maps;
  for (const auto& layout : core::tuneHeatmapLayouts(cells))
    maps.push_back(tuneHeatmapSpec(layout, means, lo, hi, bestIndex));
  return renderHeatmaps(path, maps);
}

}  // namespace peduncle::ui
