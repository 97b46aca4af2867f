#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "peduncle/core/base/Error.h"
#include "peduncle/core/cloud/LabelSchema.h"

namespace peduncle::core {

/// The precision-recall curve over all distinct score thresholds, as scikit-learn 1.2's
/// precision_recall_curve computes it (points in decreasing-threshold order here, starting
/// after the implicit (recall 0, precision 1) point).
struct PrCurve {
  std::vector<double> thresholds;  ///< distinct scores, decreasing
  std::vector<double> precision;   ///< at "score >= threshold"
  std::vector<double> recall;
  std::size_t points = 0;     ///< scored points
  std::size_t positives = 0;  ///< positive points among them
  /// Trapezoidal area under the curve including the (0, 1) end point: sklearn's
  /// auc(recall, precision).
  double aucPr = 0;
  /// Step-function area: sklearn's average_precision_score.
  double averagePrecision = 0;
  double bestF1 = 0;
  double thresholdAtBestF1 = 0;
};

/// `positive[i]` is true for a positive (peduncle) point. Sizes must match.
Result<PrCurve> precisionRecall(const std::vector<float>& scores,
                                const std::vector<uint8_t>& positive);

/// Counts at one threshold (score >= threshold is predicted positive).
struct Confusion {
  std::size_t tp = 0, fp = 0, fn = 0, tn = 0;
  double precision() const { return tp + fp ? double(tp) / double(tp + fp) : 1.0; }
  double recall() const { return tp + fn ? double(tp) / double(tp + fn) : 0.0; }
  double f1() const {
    const double p = precision(), r = recall();
    return p + r > 0 ? 2 * p * r / (p + r) : 0.0;
  }
};
Confusion confusionAt(const std::vector<float>& scores, const std::vector<uint8_t>& positive,
                      double threshold);

/// Writes threshold,precision,recall rows (atomically).
Status writePrCsv(const std::string& path, const PrCurve& curve);

/// Scores and ground truth of the labelled points of some clouds, for PR curves.
struct LabelledScores {
  std::vector<float> scores;
  std::vector<uint8_t> positive;
  /// Appends the points labelled pepper, peduncle or other plant (positive: those labelled
  /// `positiveLabel`, peduncle unless told); skips the rest.
  void append(const std::vector<float>& s, const std::vector<uint32_t>& labels,
              uint32_t positiveLabel = 2);
  /// The same with a schema's roles: the target positive, negatives negative, the rest skipped.
  void append(const std::vector<float>& s, const std::vector<uint32_t>& labels,
              const ClassRoles& roles);
};

/// The summary `evaluate --json` prints, for all points or a group.
struct EvaluationSummary {
  PrCurve curve;
  std::size_t points = 0, positives = 0;
};
Result<EvaluationSummary> summarise(const LabelledScores& scores);

}  // namespace peduncle::core
