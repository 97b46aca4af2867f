#pragma once

// `peduncle cutpose` over many clouds: each cloud's cut poses as the JSON entry the command
// reports, the whole report (with the evaluation against truth files), and the same as a plan
// for a cluster (SweepPlan.h's folder layout): one array task per cloud, whose cells/K.json
// holds that cloud's entry, and a collect that writes the report a local run writes.

#include <cstddef>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "peduncle/core/base/Error.h"
#include "peduncle/core/base/Progress.h"
#include "peduncle/core/cloud/LabelSchema.h"
#include "peduncle/core/detector/Model.h"
#include "peduncle/core/eval/SweepPlan.h"
#include "peduncle/core/pose/CloudCuts.h"
#include "peduncle/core/pose/CutEvaluation.h"

namespace peduncle::core {

struct PoseCloud {
  std::string id, path;
  std::string truth;  ///< its truth file (used with PoseSettings::truth)
  int trip = 0;       ///< for the evaluation's by_trip groups
};

/// What every cloud's cuts use.
struct PoseSettings {
  std::string model, pepperModel;  ///< the detector, and the fruit model (may be empty)
  CutPoseParams params;            ///< cut distance and threshold
  FruitSource fruit = FruitSource::Auto;
  DetectionSource detections = DetectionSource::Model;
  bool truth = false;  ///< compare each cloud with its truth file
  /// The schema the clouds' label ids are read with (null: the paper's); plans record none.
  std::shared_ptr<const LabelSchema> schema;
};

/// The detector and the optional fruit model of `settings`, loaded.
struct PoseModels {
  Model detector;
  std::optional<Model> fruit;
};
Result<PoseModels> loadPoseModels(const PoseSettings& settings);

/// One cloud's entry of the report: file, seconds, fruit_source, peppers (and with truth:
/// truth_file and one truth result per true pepper). A cloud without a truth file when truth
/// is asked for is an error naming the file looked for.
Result<nlohmann::ordered_json> cloudPosesJson(const PoseModels& models, const PoseCloud& cloud,
                                              const PoseSettings& settings,
                                              Progress* progress = nullptr);
/// The whole report from the clouds' entries, in order: model, cut_distance, threshold,
/// clouds and, with truth, the evaluation (overall, by colour, occlusion and trip).
nlohmann::ordered_json posesReport(const PoseSettings& settings,
                                   const std::vector<PoseCloud>& clouds,
                                   const std::vector<nlohmann::ordered_json>& entries);
/// A summary of cut results as the report's evaluation holds it.
nlohmann::ordered_json cutSummaryJson(const CutSummary& summary);

struct PosePlan {
  PoseSettings settings;
  std::vector<PoseCloud> clouds;
  std::string out;                     ///< the report collect writes (default DIR/cutpose.json)
  std::string dataset, split, subset;  ///< provenance
  SlurmOptions slurm;
};
/// Writes DIR/plan.json and DIR/cutpose.sbatch (one task per cloud); the models are loaded
/// first and every path made absolute.
Status writePosePlan(const std::string& dir, PosePlan plan);
Result<PosePlan> readPosePlan(const std::string& dir);
/// Cloud `index`'s entry into DIR/cells/<index>.json (atomically; a failure is written too).
Result<nlohmann::ordered_json> runPosePlanCell(const std::string& dir, std::size_t index,
                                               Progress* progress = nullptr);
struct PoseCollection {
  PosePlan plan;
  PlanStatus status;
};
/// When every cloud is done, writes plan.out (the report posesReport gives) and returns it;
/// incomplete: an Invalid error naming the missing and failed clouds.
Result<nlohmann::ordered_json> collectPosePlan(const std::string& dir,
                                               PoseCollection* collection = nullptr);

}  // namespace peduncle::core
