#pragma once

// The detector's whole train / evaluate / score paths over clouds, shared by the command line
// (`peduncle train`, `evaluate`) and the app's train and review panels.

#include <string>
#include <utility>
#include <vector>

#include "peduncle/core/detector/DetectorConfig.h"
#include "peduncle/core/detector/Model.h"
#include "peduncle/core/eval/Evaluate.h"
#include "peduncle/core/features/PreparedCloud.h"

namespace peduncle::core {

/// Trains with config.train on the labelled points of `clouds` (already prepared with
/// config.preprocess and config.features, which the model records) and records the fit quality
/// on every labelled training point (not only a maxSamples subset) in training.trainAucPr /
/// trainAveragePrecision.
Result<Model> trainDetector(const std::vector<const PreparedCloud*>& clouds,
                            const DetectorConfig& config, Progress* progress = nullptr);

/// A cloud to evaluate on and the group it counts towards (colour, trip, cloud id; may be empty).
struct EvaluationInput {
  std::string path;
  std::string group;
};

/// The group a cloud counts towards when evaluating `by` colour, trip or cloud: its colour,
/// "trip<N>" or its id; empty for any other `by` (no grouping).
std::string evaluationGroup(const std::string& by, const std::string& id, const std::string& colour,
                            int trip);

struct ModelEvaluation {
  EvaluationSummary overall;
  LabelledScores scores;  ///< the labelled points behind `overall` (for confusion at a threshold)
  /// Per group in first-seen order; groups without labelled points are left out.
  std::vector<std::pair<std::string, EvaluationSummary>> groups;
};

/// Scores every cloud through the model's own preprocessing and features and summarises the
/// labelled points, overall and per group (what `peduncle evaluate --by` prints). The classes
/// scored are the model's own (its target, negatives and ignored classes) unless `roles` says
/// otherwise; `read` carries the schema the clouds' label ids are checked against.
Result<ModelEvaluation> evaluateModel(const Model& model,
                                      const std::vector<EvaluationInput>& clouds,
                                      const PreprocessConfig& preprocess,
                                      Progress* progress = nullptr,
                                      const ClassRoles* roles = nullptr,
                                      const ReadOptions& read = {});

/// A cloud scored as the model's pipeline sees it.
struct ScoredCloud {
  PreparedCloud prepared;           ///< after the model's preprocessing, with features
  std::vector<float> scores;        ///< per prepared point
  std::vector<float> sourceScores;  ///< per input point (its voxel's score), NaN where removed
};

/// Prepares `cloud` with the model's preprocessing and features and scores it.
Result<ScoredCloud> scoreCloud(const Model& model, const LabeledCloud& cloud,
                               const std::string& name, Progress* progress = nullptr);

}  // namespace peduncle::core
