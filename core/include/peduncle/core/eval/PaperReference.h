#pragma once

#include <map>
#include <string>
#include <vector>

#include "peduncle/core/detector/Model.h"

namespace peduncle::core {

/// One result Sa et al. (RA-L 2017) report, as a reproduction sets it beside its own.
struct PaperValue {
  std::string text;  ///< as the paper states it: "0.71", "0.54-0.67", "high", "40 s"
  /// The numeric range the text stands for (low == high for a single number); both NaN when the
  /// paper only describes the result ("high", "between").
  double low, high;
  std::string where;  ///< where the paper says it, e.g. "Sec. V-A"
  bool numeric() const { return low == low && high == high; }
  /// True when `v` lies in [low - tolerance, high + tolerance]; false for a described result.
  bool agrees(double v, double tolerance) const {
    return numeric() && v >= low - tolerance && v <= high + tolerance;
  }
};

/// How many annotated clouds of each colour one subset of a split holds for one field trip
/// (the paper's Tables I-III).
struct PaperSplitCount {
  std::string split;   ///< "50-50" or "79-21"
  int trip = 0;        ///< 1 or 2
  std::string subset;  ///< "train" or "test"
  int red = 0, green = 0, mixed = 0;
  int total() const { return red + green + mixed; }
};

/// The paper's numbers, as data: what `peduncle reproduce` compares its results with.
struct PaperReference {
  /// Model selection on red peppers (Sec. V-B.1): the chosen setting and its AUC.
  Kernel selectionKernel = Kernel::Rbf;
  double selectionGamma = 0, selectionC = 0;
  PaperValue selectionAuc;
  /// The finding of the feature study on red peppers, in words, and where the paper shows it.
  std::string featureFinding, featureFindingWhere;
  /// PR AUC on the test clouds per evaluation group: "all", "trip1", "trip2" (both splits,
  /// Fig. 9) and "red", "green", "mixed" (the 50-50 model, Fig. 10).
  std::map<std::string, PaperValue> groupAuc;
  /// Speed (Sec. V-B, Fig. 12): predicting `predictPoints` points in one process and in four, and
  /// training a linear SVM on 50K points.
  std::size_t predictPoints = 0;
  PaperValue predictOneProcess, predictFourProcesses, trainLinear;
  /// Tables I-III: clouds per split, trip and subset.
  std::vector<PaperSplitCount> splitCounts;

  /// The paper's AUC for `group`, or nullptr when the paper gives none.
  const PaperValue* aucOf(const std::string& group) const;
};

/// Sa et al., "Peduncle Detection of Sweet Pepper for Autonomous Crop Harvesting: Combined
/// Colour and 3D Information", IEEE RA-L 2017.
const PaperReference& paperReference();

}  // namespace peduncle::core
