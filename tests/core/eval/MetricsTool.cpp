// Reads "score,label" rows (label 1 = positive) from stdin and prints the trapezoidal PR AUC and
// the average precision as computed by peduncle_core, for check_metrics_sklearn.py (the
// scikit-learn reference CTest runs as core.MetricsAgreeWithScikitLearn).

#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "peduncle/core/eval/Evaluate.h"

int main() {
  std::vector<float> scores;
  std::vector<uint8_t> positive;
  std::string line;
  while (std::getline(std::cin, line)) {
    const auto comma = line.find(',');
    if (comma == std::string::npos)
      continue;
    scores.push_back(std::stof(line.substr(0, comma)));
    positive.push_back(std::stoi(line.substr(comma + 1)) == 1 ? 1 : 0);
  }
  auto c = peduncle::core::precisionRecall(scores, positive);
  if (!c.ok()) {
    std::cerr << c.error().message() << "\n";
    return 2;
  }
  std::printf("%.17g %.17g\n", c.value().aucPr, c.value().averagePrecision);
  return 0;
}
