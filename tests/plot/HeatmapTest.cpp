// Heat map PNGs: a hand-made map and a tuning grid's maps, drawn headless.

#include <gtest/gtest.h>

#include <QImage>

#include <cmath>

#include "TestSupport.h"
#include "peduncle/plot/Heatmap.h"
#include "peduncle/plot/HeatmapPainter.h"

using namespace peduncle;
using peduncle::test::TempDir;

namespace {

TEST(Heatmap, CellsAreColouredByValueWithRowZeroAtTheBottom) {
  plot::HeatmapSpec spec;
  spec.title = "test";
  spec.xLabel = "x";
  spec.yLabel = "y";
  spec.xTicks = {"a", "b", "c"};
  spec.yTicks = {"0", "1"};
  spec.values = {{0.1, 0.5, 0.9}, {0.3, std::nan(""), 0.7}};
  spec.lo = 0.1;
  spec.hi = 0.9;
  spec.bestRow = 0;
  spec.bestCol = 2;
  TempDir dir;
  const std::string path = dir.file("map.png");
  ASSERT_TRUE(plot::renderHeatmaps(path, {spec}).ok());
  QImage image;
  ASSERT_TRUE(image.load(QString::fromStdString(path)));
  const QMargins margins = plot::heatmapMargins();
  // 50-pixel cells; the grid starts past the margins and some room for the axis label.
  EXPECT_GE(image.width(), margins.left() + 3 * 50);
  EXPECT_GE(image.height(), margins.top() + 2 * 50);
  plot::HeatmapGeometry g;
  g.rows = 2;
  g.cols = 3;
  g.grid = QRect(margins.left() + 28, margins.top() + 14, 3 * 50, 2 * 50);
  // A corner pixel of each cell (away from the number in its middle and the best outline).
  auto corner = [&](int row, int col) {
    const QRect r = g.cellRect(row, col);
    return image.pixel(r.left() + 6, r.top() + 6);
  };
  EXPECT_EQ(corner(0, 0), plot::heatmapColour(0.1, 0.1, 0.9).rgb());
  EXPECT_EQ(corner(0, 1), plot::heatmapColour(0.5, 0.1, 0.9).rgb());
  EXPECT_EQ(corner(1, 0), plot::heatmapColour(0.3, 0.1, 0.9).rgb());
  EXPECT_EQ(corner(1, 1), qRgb(235, 235, 235));  // NaN: not computed
  EXPECT_LT(g.cellRect(1, 0).top(), g.cellRect(0, 0).top());
  // The best cell, and only it, is outlined in red.
  auto redIn = [&](const QRect& r) {
    std::size_t n = 0;
    for (int y = r.top(); y <= r.bottom(); ++y)
      for (int x = r.left(); x <= r.right(); ++x)
        n += image.pixel(x, y) == qRgb(255, 0, 0) ? 1 : 0;
    return n;
  };
  EXPECT_GT(redIn(g.cellRect(0, 2)), 50u);
  EXPECT_EQ(redIn(g.cellRect(0, 0)), 0u);
}

TEST(Heatmap, ColourScaleRunsFromDarkToBright) {
  EXPECT_LT(plot::heatmapColour(0, 0, 1).valueF(), plot::heatmapColour(1, 0, 1).valueF());
  EXPECT_EQ(plot::heatmapColour(3, 2, 2), plot::heatmapColour(0.5, 0, 1));  // one value: middle
}

TEST(Heatmap, TuneHeatmapsDrawOneMapPerKernelWithTheBestCellOutlined) {
  const auto cells =
      core::customGrid({core::Kernel::Linear, core::Kernel::Rbf}, {0.01, 0.1}, {1, 100}, {});
  std::vector<core::TuneRow> rows;
  for (std::size_t c = 0; c < cells.size(); ++c)
    for (int fold = 0; fold < 2; ++fold) {
      core::TuneRow r;
      r.cell = cells[c];
      r.fold = fold;
      r.aucPr = 0.4 + 0.05 * double(c) + 0.01 * fold;
      rows.push_back(r);
    }
  const auto means = core::meanAucPerCell(cells, rows);
  const auto best = core::bestMeanIndex(means);
  // The AUCs rise with the cell index, so the best cell is the last one.
  ASSERT_EQ(best, static_cast<std::ptrdiff_t>(cells.size()) - 1);
  const auto layouts = core::tuneHeatmapLayouts(cells);
  ASSERT_EQ(layouts.size(), 2u);
  const auto spec = plot::tuneHeatmapSpec(layouts[1], means, 0.4, 0.8, best);
  EXPECT_EQ(spec.title, "rbf: mean validation AUC");
  EXPECT_EQ(spec.xLabel, "log2 C");
  EXPECT_EQ(spec.values.size(), 2u);
  // The outline sits where the layout put the best cell.
  int row = -1, col = -1;
  for (std::size_t r = 0; r < layouts[1].cell.size(); ++r)
    for (std::size_t c = 0; c < layouts[1].cell[r].size(); ++c)
      if (layouts[1].cell[r][c] == best) {
        row = static_cast<int>(r);
        col = static_cast<int>(c);
      }
  ASSERT_GE(row, 0);
  EXPECT_EQ(spec.bestRow, row);
  EXPECT_EQ(spec.bestCol, col);

  TempDir dir;
  const std::string path = dir.file("heatmap.png");
  ASSERT_TRUE(plot::renderTuneHeatmaps(path, cells, rows, cells[std::size_t(best)]).ok());
  QImage image;
  ASSERT_TRUE(image.load(QString::fromStdString(path)));
  // Two maps side by side: wider than one grid of two 50-pixel columns, twice over.
  EXPECT_GT(image.width(), 2 * (2 * 50));
  std::size_t red = 0, coloured = 0;
  for (int y = 0; y < image.height(); ++y)
    for (int x = 0; x < image.width(); ++x) {
      const QRgb p = image.pixel(x, y);
      red += p == qRgb(255, 0, 0) ? 1 : 0;
      coloured += QColor::fromRgb(p).saturation() > 100 ? 1 : 0;
    }
  EXPECT_GT(red, 50u);
  EXPECT_GT(coloured, 6u * 40 * 40);  // six cells, mostly filled
}

}  // namespace
