#include "peduncle/core/eval/Evaluate.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <sstream>

#include "peduncle/core/base/AtomicFile.h"
#include "peduncle/core/cloud/LabelSchema.h"

namespace peduncle::core {

Result<PrCurve> precisionRecall(const std::vector<float>& scores,
                                const std::vector<uint8_t>& positive) {
  if (scores.size() != positive.size())
    return Error{"",
                 "precision-recall: " + std::to_string(scores.size()) + " scores for " +
                     std::to_string(positive.size()) + " labels",
                 ErrorKind::Invalid};
  if (scores.empty())
    return Error{"", "precision-recall: no labelled points to evaluate", ErrorKind::Invalid};
  for (float s : scores)
    if (!std::isfinite(s))
      return Error{"", "precision-recall: a score is NaN or infinite", ErrorKind::Invalid};
  const std::size_t n = scores.size();
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return scores[a] > scores[b] || (scores[a] == scores[b] && a < b);
  });
  PrCurve c;
  c.points = n;
  c.positives = static_cast<std::size_t>(std::count(positive.begin(), positive.end(), 1));
  std::size_t tp = 0, fp = 0;
  for (std::size_t k = 0; k < n;) {
    const float t = scores[order[k]];
    while (k < n && scores[order[k]] == t) {
      if (positive[order[k]])
        ++tp;
      else
        ++fp;
      ++k;
    }
    c.thresholds.push_back(t);
    c.precision.push_back(double(tp) / double(tp + fp));
    c.recall.push_back(c.positives ? double(tp) / double(c.positives) : 1.0);
  }
  double prevRecall = 0.0, prevPrecision = 1.0;
  for (std::size_t j = 0; j < c.thresholds.size(); ++j) {
    const double r = c.recall[j], p = c.precision[j];
    c.averagePrecision += (r - prevRecall) * p;
    c.aucPr += (r - prevRecall) * (p + prevPrecision) * 0.5;
    const double f1 = p + r > 0 ? 2 * p * r / (p + r) : 0.0;
    if (f1 > c.bestF1) {
      c.bestF1 = f1;
      c.thresholdAtBestF1 = c.thresholds[j];
    }
    prevRecall = r;
    prevPrecision = p;
  }
  return c;
}

Confusion confusionAt(const std::vector<float>& scores, const std::vector<uint8_t>& positive,
                      double threshold) {
  Confusion c;
  for (std::size_t i = 0; i < scores.size() && i < positive.size(); ++i) {
    const bool predicted = scores[i] >= threshold;
    if (positive[i])
      (predicted ? c.tp : c.fn)++;
    else
      (predicted ? c.fp : c.tn)++;
  }
  return c;
}

Status writePrCsv(const std::string& path, const PrCurve& curve) {
  return writeFileAtomically(path, [&](std::ostream& out) -> std::string {
    out << "threshold,precision,recall\n";
    char line[96];
    for (std::size_t j = 0; j < curve.thresholds.size(); ++j) {
      const int n = std::snprintf(line, sizeof(line), "%.9g,%.9g,%.9g\n", curve.thresholds[j],
                                  curve.precision[j], curve.recall[j]);
      out.write(line, n);
    }
    return {};
  });
}

void LabelledScores::append(const std::vector<float>& s, const std::vector<uint32_t>& labels,
                            uint32_t positiveLabel) {
  append(s, labels, ClassRoles::paper(positiveLabel));
}

void LabelledScores::append(const std::vector<float>& s, const std::vector<uint32_t>& labels,
                            const ClassRoles& roles) {
  for (std::size_t i = 0; i < s.size() && i < labels.size(); ++i) {
    const int role = roles.roleOf(labels[i]);
    if (role == 0)
      continue;
    scores.push_back(s[i]);
    positive.push_back(role > 0 ? 1 : 0);
  }
}

Result<EvaluationSummary> summarise(const LabelledScores& scores) {
  if (scores.scores.empty())
    return Error{"", "no labelled points to evaluate (label some points pepper, peduncle or other)",
                 ErrorKind::Invalid};
  auto curve = precisionRecall(scores.scores, scores.positive);
  if (!curve.ok())
    return curve.error();
  EvaluationSummary s;
  s.curve = std::move(curve).value();
  s.points = s.curve.points;
  s.positives = s.curve.positives;
  return s;
}

}  // namespace peduncle::core
