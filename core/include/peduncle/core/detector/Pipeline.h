#pragma once

#include <string>
#include <vector>

#include "peduncle/core/detector/BatchPredictor.h"
#include "peduncle/core/detector/Model.h"
#include "peduncle/core/eval/Evaluate.h"
#include "peduncle/core/features/Features.h"
#include "peduncle/core/features/Preprocess.h"
#include "peduncle/core/io/CloudIO.h"

namespace peduncle::core {

/// A cloud read, preprocessed and turned into features: what train, predict and evaluate
/// (CLI and GUI alike) work on.
struct PreparedCloud {
  std::string path;
  std::string name;  ///< file name without folder, for reports
  CloudFileInfo info;
  LabeledCloud cloud;  ///< after preprocessing
  std::vector<int32_t> sourceToOut;
  std::size_t sourcePoints = 0;
  FeatureMatrix features;
};

/// Reads `path`, preprocesses and computes features. Errors name the file.
Result<PreparedCloud> prepareCloud(const std::string& path, const PreprocessConfig& preprocess,
                                   const FeatureConfig& features, Progress* progress = nullptr);
/// The same from a cloud already in memory (the GUI's open cloud).
Result<PreparedCloud> prepareCloud(const LabeledCloud& cloud, const std::string& name,
                                   const PreprocessConfig& preprocess,
                                   const FeatureConfig& features, Progress* progress = nullptr);

/// Scores and ground truth of the labelled points of some clouds, for PR curves.
struct LabelledScores {
  std::vector<float> scores;
  std::vector<uint8_t> positive;
  void append(const std::vector<float>& s, const std::vector<uint32_t>& labels);
};

/// The summary `evaluate --json` prints, for all points or a group.
struct EvaluationSummary {
  PrCurve curve;
  std::size_t points = 0, positives = 0;
};
Result<EvaluationSummary> summarise(const LabelledScores& scores);

/// Scales a Progress into [begin, end) of a parent's range, for multi-step work.
class SubProgress {
 public:
  SubProgress(Progress* parent, double begin, double end, std::string prefix = {});
  Progress* get() { return m_parent ? &m_child : nullptr; }

 private:
  Progress* m_parent;
  Progress m_child;
};

}  // namespace peduncle::core
