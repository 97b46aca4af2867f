#pragma once

#include <QImage>
#include <QPoint>
#include <QRect>
#include <QString>
#include <QWidget>
#include <vector>

#include "peduncle/core/eval/Tune.h"
#include "peduncle/plot/Heatmap.h"
#include "peduncle/plot/HeatmapPainter.h"

namespace peduncle::ui {

/// One kernel's part of a tuning grid as a heat map: columns log2 C, rows log2 gamma (one row
/// for linear), each finished cell coloured by its mean validation AUC with the number in it
/// when it fits, unfinished cells hatched, the best finished cell outlined. Hovering a cell
/// shows kernel, gamma, C, mean and per-fold AUCs; clicking a finished cell emits cellClicked.
/// It draws through plot::paintHeatmap, as the PNG export and `peduncle tune`'s heatmap.png do.
class TuneHeatMap : public QWidget {
  Q_OBJECT
 public:
  explicit TuneHeatMap(const core::TuneHeatmapLayout& layout, QWidget* parent = nullptr);

  core::Kernel kernel() const { return m_layout.kernel; }
  const core::TuneHeatmapLayout& layout() const { return m_layout; }
  int gammaCount() const { return static_cast<int>(m_layout.gammas.size()); }  ///< rows
  int cCount() const { return static_cast<int>(m_layout.Cs.size()); }          ///< columns
  double gamma(int gammaIndex) const;                                          ///< 0 for linear
  double C(int cIndex) const;

  /// Results over the whole grid the layout indexes into: per grid cell the mean validation
  /// AUC (NaN = not finished) and its AUC per fold (one entry per fold, NaN = not yet); colours
  /// on [lo, hi]. The best finished cell of this map is outlined: the best of `bestOf` (means
  /// of the cells that may be the best, NaN for the others; empty: `means`).
  void setResults(const std::vector<double>& means,
                  const std::vector<std::vector<double>>& foldAucs, double lo, double hi,
                  const std::vector<double>& bestOf = {});

  /// The cell's mean validation AUC; NaN when it is not finished (or not in the grid).
  double value(int gammaIndex, int cIndex) const;
  bool isFinished(int gammaIndex, int cIndex) const;
  std::vector<double> foldAucs(int gammaIndex, int cIndex) const;
  int finishedCount() const;
  /// The best finished cell of this map (the first of the highest means in grid order);
  /// false when none is finished.
  bool bestCell(int* gammaIndex, int* cIndex) const;

  /// Where a cell is drawn, in widget coordinates.
  QRect cellRect(int gammaIndex, int cIndex) const;
  /// The cell under a widget position: false outside the grid.
  bool cellAt(const QPoint& position, int* gammaIndex, int* cIndex) const;
  /// What hovering the cell shows.
  QString cellToolTip(int gammaIndex, int cIndex) const;

  /// What is drawn, as data (the panel's PNG export renders these).
  const plot::HeatmapSpec& spec() const { return m_spec; }
  /// Paints the map into `area` of any paint device, as the widget shows it.
  void paintInto(QPainter& painter, const QRect& area) const;
  /// The map painted on white into an image of `size`.
  QImage toImage(const QSize& size) const;

  QSize sizeHint() const override;
  QSize minimumSizeHint() const override;

 signals:
  /// A finished cell was clicked (gamma is 0 for linear).
  void cellClicked(peduncle::core::Kernel kernel, double gamma, double C);

 protected:
  void paintEvent(QPaintEvent* event) override;
  bool event(QEvent* event) override;
  void mousePressEvent(QMouseEvent* event) override;
  void mouseReleaseEvent(QMouseEvent* event) override;
  void mouseMoveEvent(QMouseEvent* event) override;
  void leaveEvent(QEvent* event) override;

 private:
  plot::HeatmapGeometry geometryFor(const QRect& area) const;
  bool validCell(int gammaIndex, int cIndex) const;

  core::TuneHeatmapLayout m_layout;
  plot::HeatmapSpec m_spec;
  std::vector<std::vector<std::vector<double>>> m_folds;  ///< [gamma][C]: per-fold AUCs
  QPoint m_pressed{-1, -1};  ///< (C index, gamma index) under the button press
  QPoint m_hover{-1, -1};
};

}  // namespace peduncle::ui

Q_DECLARE_METATYPE(peduncle::core::Kernel)
