#include "peduncle/plot/HeatmapPainter.h"

#include <QFontMetrics>
#include <QPainter>

#include <algorithm>
#include <cmath>

namespace peduncle::plot {

namespace {

/// Pixel `i` of `n` equal parts of [start, start + length).
int split(int start, int length, int n, int i) {
  return start + static_cast<int>((static_cast<long long>(length) * i) / std::max(1, n));
}

}  // namespace

QRect HeatmapGeometry::cellRect(int row, int col) const {
  // Row 0 at the bottom: the screen's row index counts down from the top.
  const int screenRow = rows - 1 - row;
  const int x0 = split(grid.left(), grid.width(), cols, col);
  const int x1 = split(grid.left(), grid.width(), cols, col + 1);
  const int y0 = split(grid.top(), grid.height(), rows, screenRow);
  const int y1 = split(grid.top(), grid.height(), rows, screenRow + 1);
  return QRect(QPoint(x0, y0), QPoint(x1 - 1, y1 - 1));
}

bool HeatmapGeometry::cellAt(const QPoint& point, int* row, int* col) const {
  if (rows <= 0 || cols <= 0 || !grid.contains(point))
    return false;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c)
      if (cellRect(r, c).contains(point)) {
        *row = r;
        *col = c;
        return true;
      }
  return false;
}

QMargins heatmapMargins() {
  return QMargins(92, 40, 16, 48);
}

QColor heatmapColour(double value, double lo, double hi) {
  const double t = hi > lo ? std::clamp((value - lo) / (hi - lo), 0.0, 1.0) : 0.5;
  return QColor::fromHsvF(0.66 - 0.5 * t, 0.85, 0.35 + 0.6 * t);
}

void paintHeatmap(QPainter& p, const HeatmapSpec& m, const HeatmapGeometry& g) {
  p.save();
  QFont font = p.font();
  font.setPixelSize(12);
  font.setBold(false);
  QFont bold = font;
  bold.setBold(true);
  bold.setPixelSize(14);
  p.setFont(bold);
  p.setPen(Qt::black);
  p.drawText(QRect(g.grid.left() - 40, g.grid.top() - 32, g.grid.width() + 80, 22),
             Qt::AlignHCenter | Qt::TextDontClip, QString::fromStdString(m.title));
  p.setFont(font);
  const QFontMetrics metrics(font);
  const int textWidth = metrics.horizontalAdvance("0.000"), textHeight = metrics.height();
  const int rows = std::min<int>(g.rows, static_cast<int>(m.values.size()));
  for (int r = 0; r < rows; ++r) {
    const auto& line = m.values[static_cast<std::size_t>(r)];
    const int cols = std::min<int>(g.cols, static_cast<int>(line.size()));
    for (int c = 0; c < cols; ++c) {
      const double v = line[static_cast<std::size_t>(c)];
      const QRect rect = g.cellRect(r, c);
      if (std::isnan(v)) {
        p.fillRect(rect, QColor(235, 235, 235));
        if (m.hatchMissing)
          p.fillRect(rect, QBrush(QColor(200, 200, 200), Qt::BDiagPattern));
      } else {
        const double t = m.hi > m.lo ? std::clamp((v - m.lo) / (m.hi - m.lo), 0.0, 1.0) : 0.5;
        p.fillRect(rect, heatmapColour(v, m.lo, m.hi));
        if (rect.width() >= textWidth + 4 && rect.height() >= textHeight) {
          p.setPen(t > 0.6 ? Qt::black : Qt::white);
          p.drawText(rect, Qt::AlignCenter, QString::number(v, 'f', 3));
        }
      }
    }
  }
  // Thin white lines between cells keep neighbours of similar colour apart.
  p.setPen(QPen(Qt::white, 1));
  for (int c = 1; c < g.cols; ++c) {
    const int x = g.cellRect(0, c).left();
    p.drawLine(x, g.grid.top(), x, g.grid.bottom());
  }
  for (int r = 1; r < g.rows; ++r) {
    const int y = g.cellRect(r, 0).bottom() + 1;
    p.drawLine(g.grid.left(), y, g.grid.right(), y);
  }
  if (m.bestRow >= 0 && m.bestRow < g.rows && m.bestCol >= 0 && m.bestCol < g.cols) {
    p.setPen(QPen(Qt::red, 3));
    p.setBrush(Qt::NoBrush);
    p.drawRect(g.cellRect(m.bestRow, m.bestCol).adjusted(1, 1, -1, -1));
  }
  p.setPen(Qt::black);
  // Every tick label when they fit side by side, else every second, third...
  int widest = 0;
  for (const auto& t : m.xTicks)
    widest = std::max(widest, metrics.horizontalAdvance(QString::fromStdString(t)));
  const int cellWidth = g.cols > 0 ? std::max(1, g.grid.width() / g.cols) : 1;
  const int step = std::max(1, (widest + 6 + cellWidth - 1) / cellWidth);
  for (int c = 0; c < g.cols && c < static_cast<int>(m.xTicks.size()); c += step) {
    const QRect cell = g.cellRect(0, c);
    p.drawText(QRect(cell.left() - 10, g.grid.bottom() + 4, cell.width() + 20, 18),
               Qt::AlignHCenter | Qt::TextDontClip,
               QString::fromStdString(m.xTicks[static_cast<std::size_t>(c)]));
  }
  for (int r = 0; r < g.rows && r < static_cast<int>(m.yTicks.size()); ++r) {
    const QRect cell = g.cellRect(r, 0);
    p.drawText(QRect(g.grid.left() - 60, cell.top(), 56, cell.height()),
               Qt::AlignRight | Qt::AlignVCenter | Qt::TextDontClip,
               QString::fromStdString(m.yTicks[static_cast<std::size_t>(r)]));
  }
  p.drawText(QRect(g.grid.left(), g.grid.bottom() + 24, std::max(g.grid.width(), 60), 20),
             Qt::AlignHCenter | Qt::TextDontClip, QString::fromStdString(m.xLabel));
  p.translate(g.grid.left() - 80, g.grid.center().y());
  p.rotate(-90);
  p.drawText(QRect(-g.grid.height() / 2 - 40, -10, g.grid.height() + 80, 20),
             Qt::AlignHCenter | Qt::TextDontClip, QString::fromStdString(m.yLabel));
  p.restore();
}

}  // namespace peduncle::plot
