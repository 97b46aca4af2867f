#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "peduncle/core/base/Error.h"
#include "peduncle/core/eval/Tune.h"

namespace peduncle::plot {

/// A heat map: rows x cols values in [lo, hi] (NaN = not computed), labelled axes, the cell
/// `best` (row, col) outlined; row 0 is drawn at the bottom. Used by `peduncle tune` and the
/// GUI's tuning panel (its widgets and its export draw through the same painter).
struct HeatmapSpec {
  std::string title, xLabel, yLabel;
  std::vector<std::string> xTicks, yTicks;
  std::vector<std::vector<double>> values;  ///< [row][col]
  double lo = 0, hi = 1;
  int bestRow = -1, bestCol = -1;
  bool hatchMissing = false;  ///< NaN cells hatched (still to come) instead of flat grey
};
/// The maps side by side in one PNG (50-pixel cells), written atomically.
core::Status renderHeatmaps(const std::string& path, const std::vector<HeatmapSpec>& maps);

/// The heat map of one layout of a tuning grid: `means` holds one mean validation AUC per grid
/// cell (NaN = not finished), coloured on [lo, hi]; the grid cell `best` (if in this layout) is
/// outlined. Title "KERNEL: mean validation AUC", axes log2 C and log2 gamma.
HeatmapSpec tuneHeatmapSpec(const core::TuneHeatmapLayout& layout, const std::vector<double>& means,
                            double lo, double hi, std::ptrdiff_t best);
/// heatmap.png of a tuning run (`peduncle tune`, `reproduce`): one map per kernel (and poly
/// degree), one colour scale over all of them, `best` outlined.
core::Status renderTuneHeatmaps(const std::string& path, const std::vector<core::TuneCell>& cells,
                                const std::vector<core::TuneRow>& rows, const core::TuneCell& best);

}  // namespace peduncle::plot
