#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "peduncle/core/base/Error.h"
#include "peduncle/core/eval/Evaluate.h"

namespace peduncle::plot {

/// One precision-recall curve for a chart; the legend shows the name with AUC and AP.
struct PrSeries {
  std::string name;
  const core::PrCurve* curve = nullptr;
};

/// Draws precision-recall curves (recall on x, precision on y) into a PNG, written atomically.
/// Works without a display: it creates an offscreen QGuiApplication when none exists.
core::Status renderPrChart(const std::string& path, const std::string& title,
                           const std::vector<PrSeries>& series, int width = 900, int height = 700);

/// Colour of series `index` in charts (shared with the GUI's Qt Charts views).
std::array<int, 3> seriesColour(std::size_t index);

/// A curve's legend entry in every chart: "<name>  AUC 0.812  AP 0.790" (trapezoidal area and
/// average precision, three decimals).
std::string prLegendText(const std::string& name, const core::PrCurve& curve);

}  // namespace peduncle::plot
