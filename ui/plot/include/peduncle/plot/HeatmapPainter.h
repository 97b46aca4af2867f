#pragma once

#include <QColor>
#include <QMargins>
#include <QPoint>
#include <QRect>

#include "peduncle/plot/Heatmap.h"

class QPainter;

namespace peduncle::plot {

/// Where a heat map's cells lie: `grid` holds rows x cols cells, row 0 at the bottom. Cells
/// share the grid's pixels evenly (they differ by at most one pixel).
struct HeatmapGeometry {
  QRect grid;
  int rows = 0, cols = 0;
  QRect cellRect(int row, int col) const;
  /// The cell under `point`; false outside the grid.
  bool cellAt(const QPoint& point, int* row, int* col) const;
};

/// Room paintHeatmap needs around the grid for the title, tick labels and axis labels.
QMargins heatmapMargins();

/// The colour scale of heat maps: dark blue (lo) through green to yellow (hi), readable in
/// greyscale; a single value (hi <= lo) sits in the middle.
QColor heatmapColour(double value, double lo, double hi);

/// Paints one heat map into `geometry`: cells coloured by value with the value written in
/// them where it fits, NaN cells grey (or hatched), the best cell outlined in red, tick labels,
/// axis labels and the title above. The PNGs and the app's widgets both draw with this.
void paintHeatmap(QPainter& painter, const HeatmapSpec& spec, const HeatmapGeometry& geometry);

}  // namespace peduncle::plot
