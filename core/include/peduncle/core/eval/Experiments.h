#pragma once

// The paper's experiments (Sa et al. 2017, Sec. V) on a dataset manifest with its 50-50 and
// 79-21 splits, as one GUI-free function returning plain data. `peduncle reproduce` writes its
// report from the result; the paper's own numbers are in PaperReference.h.

#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include "peduncle/core/base/Error.h"
#include "peduncle/core/base/Progress.h"
#include "peduncle/core/detector/DetectorConfig.h"
#include "peduncle/core/eval/Evaluate.h"
#include "peduncle/core/eval/Tune.h"

namespace peduncle::core {

struct ExperimentsOptions {
  std::string manifest;  ///< dataset manifest with "50-50" and "79-21" splits
  /// Working folder: cache/ (features per cloud and configuration, shared by every experiment)
  /// and model_selection/ (tune.csv, best.model). Created when missing.
  std::string workDir;
  std::size_t maxSamples = 6000;        ///< stratified training sample per model
  std::size_t selectionSamples = 2000;  ///< per fit in the model-selection sweep
  /// Model selection grid: empty lists = the paper's 16 settings per kernel.
  std::vector<double> selectionGammas, selectionCs;
  int selectionFolds = 3;
  int selectionThreads = 0;  ///< cells of the model-selection sweep at once (0 = all cores)
  /// The classes every model learns and is scored on (`--target`/`--ignore`, the dataset's
  /// `target`/`ignore`; the paper's: peduncle against pepper and other plant) and a user
  /// schema's class names for the model files (empty: the paper's).
  ClassRoles roles;
  std::map<uint32_t, std::string> labelNames;
  /// The schema the clouds' ids are checked against (null: the paper's).
  std::shared_ptr<const LabelSchema> schema;
};

/// Section 1, model selection on red peppers: the grid, its rows and, per kernel, the best cell.
struct ModelSelection {
  struct KernelBest {
    Kernel kernel = Kernel::Rbf;
    TuneCell cell;
    double meanAucPr = 0;
  };
  std::size_t trainClouds = 0;  ///< red clouds of the 50-50 training set
  int folds = 0;
  DetectorConfig config;              ///< features and preprocessing the sweep used
  std::vector<TuneCell> cells;        ///< the grid
  std::vector<TuneRow> rows;          ///< every cell x fold
  std::vector<double> means;          ///< mean validation AUC per cell
  TuneCell best;                      ///< best cell overall
  std::vector<KernelBest> perKernel;  ///< linear, rbf, poly
  /// Mean validation AUC of the paper's setting (RBF, gamma 0.01, C 100), NaN when the grid
  /// does not hold it.
  double paperSettingMeanAucPr = 0;
  std::string tuneCsv;  ///< the full table, in workDir
};

/// One model: a configuration trained on one split's training clouds (or a part of them) and
/// evaluated on its test clouds.
struct ExperimentRun {
  std::string name;   ///< "hsv linear", "paper", "paper+hue2", "best", ...
  std::string split;  ///< "50-50" or "79-21"
  DetectorConfig config;
  std::size_t trainClouds = 0, testClouds = 0;
  std::size_t trainPoints = 0, supportVectors = 0;
  double trainSeconds = 0;
  /// Per group of the test clouds' labelled points: "all", "trip<N>", and the colours
  /// (groups without labelled points are left out). Curves included, for the charts.
  std::map<std::string, EvaluationSummary> groups;
  /// The group's summary, or nullptr when it has no labelled points.
  const EvaluationSummary* group(const std::string& groupName) const;
};

/// Section 5, speed: the 50-50 paper-config model predicting up to the paper's 6,094 points.
struct SpeedResult {
  std::size_t points = 0, supportVectors = 0;
  int threads = 0;  ///< cores used for the all-cores timing
  double predictSecondsOneCore = 0, predictSecondsAllCores = 0;
  double trainSeconds = 0;  ///< training that model
  std::size_t trainPoints = 0;
};

/// Clouds of one split, trip and subset, by colour (to set beside the paper's Tables I-III).
struct SplitCount {
  std::string split, subset;
  int trip = 0;
  int red = 0, green = 0, mixed = 0;
};

struct ExperimentsResult {
  std::string datasetName;
  std::size_t clouds = 0;
  std::vector<SplitCount> splitCounts;
  ModelSelection modelSelection;
  /// Section 2: hsv and hsv+fpfh, linear and rbf, on the red clouds of the 50-50 split.
  std::vector<ExperimentRun> featuresRed;
  /// Sections 3, 4 and 6: "paper", "paper+hue2", "paper+fpfh-ms", "paper+context" and "best",
  /// each on "50-50" and "79-21", in that order.
  std::vector<ExperimentRun> ablation;
  SpeedResult speed;
  /// The 50-50 models of "paper" and "best", saved as workDir/models/NAME-50-50.model (what
  /// reproduce's cut-pose section runs): name -> path.
  std::map<std::string, std::string> models;
  double seconds = 0;  ///< the whole run

  /// The ablation run of `config` on `split`, or nullptr.
  const ExperimentRun* run(const std::string& config, const std::string& split) const;
};

/// Runs the experiments. Errors name the manifest (bad dataset) or the working folder;
/// cancelling `progress` returns Error::cancelled(). It runs experimentTasks() one after the
/// other (runExperimentTask) and assembles them (assembleExperiments), as a plan does on a
/// cluster.
Result<ExperimentsResult> runExperiments(const ExperimentsOptions& options,
                                         Progress* progress = nullptr);

// --- the experiments as tasks (one per model), for a plan on a cluster ------------------------

/// One task: the model-selection sweep, or one model of the feature study or the ablation.
struct ExperimentTask {
  std::string section;  ///< "model_selection", "features_red" or "ablation"
  std::string name;     ///< the run's name ("hsv linear", "paper+hue2", ...)
  std::string split;    ///< "50-50" or "79-21"
  DetectorConfig config;
};
/// Every task, in the order the report lists them: the model selection, the four feature-study
/// models, then the ablation (each configuration on 50-50, then 79-21).
std::vector<ExperimentTask> experimentTasks();

/// What one task computed.
struct ExperimentTaskResult {
  ModelSelection selection;  ///< the model-selection task's
  ExperimentRun run;         ///< the others'
  bool hasSpeed = false;     ///< the "paper" 50-50 task also times the speed section
  SpeedResult speed;
  std::string model;  ///< the "paper" and "best" 50-50 tasks save their model: its path
  double seconds = 0;
};

/// Checks the dataset has what the experiments need (the splits, the red clouds); the error
/// names the manifest.
Status checkExperimentsDataset(const ExperimentsOptions& options);
/// Runs task `index` of experimentTasks(): features in workDir's cache (shared by concurrent
/// tasks), a saved model under workDir/models, the sweep's tune.csv under model_selection/.
Result<ExperimentTaskResult> runExperimentTask(const ExperimentsOptions& options, std::size_t index,
                                               Progress* progress = nullptr);
/// The tasks' results, one per task in order, as the ExperimentsResult runExperiments returns
/// (its `seconds` the tasks' sum).
Result<ExperimentsResult> assembleExperiments(const ExperimentsOptions& options,
                                              const std::vector<ExperimentTaskResult>& tasks);

}  // namespace peduncle::core
