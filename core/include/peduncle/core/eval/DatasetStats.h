#pragma once

#include <array>
#include <map>
#include <string>
#include <vector>

#include "peduncle/core/io/Dataset.h"

namespace peduncle::core {

constexpr int kHueBins = 18;                        ///< 20 degrees each
using HueHistogram = std::array<double, kHueBins>;  ///< normalised to sum 1

/// Per-class statistics of a labelled dataset, to show it behaves like the paper's data.
struct DatasetStats {
  std::size_t clouds = 0;
  double meanPoints = 0, minPoints = 0, maxPoints = 0;
  double peduncleFraction = 0;  ///< of all points
  /// Hue histograms by "<class>/<pepper colour>", e.g. "peduncle/green", "pepper/red".
  std::map<std::string, HueHistogram> hue;
  /// Histogram intersection (0..1) of the peduncle hue with the pepper body hue, per colour.
  std::map<std::string, double> peduncleBodyHueOverlap;
};

Result<DatasetStats> datasetStatistics(const Dataset& dataset, Progress* progress = nullptr);

double histogramIntersection(const HueHistogram& a, const HueHistogram& b);

}  // namespace peduncle::core
