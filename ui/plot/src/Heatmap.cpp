#include "peduncle/plot/Heatmap.h"

#include <QImage>
#include <QPainter>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "PngImage.h"
#include "peduncle/plot/HeatmapPainter.h"

namespace peduncle::plot {

core::Status renderHeatmaps(const std::string& path, const std::vector<HeatmapSpec>& maps) {
  detail::ensureGuiApplication();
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
  return detail::savePng(path, image);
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

}  // namespace peduncle::plot
