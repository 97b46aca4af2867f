#pragma once

// Heavy work as data, for a cluster: a plan folder holds plan.json (what to compute, one entry
// per task) and a ready Slurm batch script; each array task computes one entry into
// cells/K.json (atomically); collecting merges the cells into the usual outputs and names the
// missing and failed ones. Nothing here needs Slurm: `--cell K` in a shell loop gives the same
// files. The CLI and the app call these functions.

#include <cstddef>
#include <string>
#include <vector>

#include "peduncle/core/base/Error.h"
#include "peduncle/core/base/Progress.h"
#include "peduncle/core/eval/Tune.h"

namespace peduncle::core {

/// What the batch script asks Slurm for. Zero / empty values are filled from the estimate.
struct SlurmOptions {
  int cpusPerTask = 1;             ///< threads of one task (folds of a cell in parallel)
  std::string time;                ///< --time as Slurm reads it ("HH:MM:SS", "D-HH:MM:SS")
  std::size_t memMb = 0;           ///< --mem in MB
  int maxParallel = 0;             ///< the array's "%N" throttle; 0 = none
  std::string jobName;             ///< --job-name; empty = "peduncle-<kind>"
  std::vector<std::string> extra;  ///< further lines, each "--partition=gpu" style
  std::string program;             ///< the peduncle binary the tasks run; empty = this process's
};

/// Rough per-task needs, from the clouds' sizes (the user can override both).
struct TaskEstimate {
  double seconds = 0;
  std::size_t memMb = 0;
};

/// "0-3,7,9-10" for sorted indices (Slurm's --array syntax).
std::string arrayRanges(const std::vector<std::size_t>& indices);
/// Slurm's --time text for `seconds` rounded up to whole minutes, at least 10 minutes.
std::string slurmTime(double seconds);
/// The path of the running executable (/proc/self/exe), or empty.
std::string currentExecutable();

/// A plan's state after its tasks ran.
struct PlanStatus {
  std::size_t tasks = 0;
  std::vector<std::size_t> done, missing, failed;
  std::vector<std::string> failedReasons;  ///< one per failed task: what its file says
  bool complete() const { return missing.empty() && failed.empty(); }
  /// "missing cells 1, 4; failed cells 2 (rbf cell: ...)" for a person.
  std::string describe(const std::string& noun = "cell") const;
  /// The sbatch line that runs only the missing and failed tasks of `script`.
  std::string resubmitCommand(const std::string& script) const;
};

// --- tune ------------------------------------------------------------------------------------

/// A tune plan: the options every cell uses, where the plan came from, and what to ask Slurm.
struct TunePlan {
  TuneOptions options;  ///< outDir = where collect writes; cacheDir = the shared feature cache
  std::string dataset, split;  ///< provenance, when the clouds came from a manifest
  SlurmOptions slurm;
};

/// Writes DIR/plan.json and DIR/tune.sbatch (`#SBATCH --array=0-N`, one task per cell) and
/// creates DIR/cells and DIR/logs. Paths are made absolute so tasks on other machines of a
/// shared file system find them. An empty options.outDir means DIR; an empty cacheDir DIR/cache.
Status writeTunePlan(const std::string& dir, TunePlan plan);
/// Reads DIR/plan.json back (every field checked; an error names the file and the field).
Result<TunePlan> readTunePlan(const std::string& dir);
/// The per-cell estimate writeTunePlan puts in the script.
TaskEstimate estimateTuneCell(const TuneOptions& options);

/// Outcome of one cell.
struct TuneCellResult {
  std::vector<TuneRow> rows;  ///< one per fold
  std::size_t featuresComputed = 0;
  double seconds = 0;
};
/// Computes cell `index` of the plan in DIR (every fold, options.threads at a time) and writes
/// DIR/cells/<index>.json atomically; a failure is written there too (and returned), so collect
/// can name it. Cancelled work writes nothing.
Result<TuneCellResult> runTunePlanCell(const std::string& dir, std::size_t index,
                                       Progress* progress = nullptr);

/// The cells' rows read back, in grid order, and which cells are missing or failed.
struct TuneCollection {
  TunePlan plan;
  PlanStatus status;
  std::vector<TuneRow> rows;
};
/// Reads every DIR/cells/K.json of the plan in DIR. A file of another plan (the plan was
/// rewritten) or for another cell counts as failed.
Result<TuneCollection> readTuneCells(const std::string& dir);
/// readTuneCells, then, when every cell is done, what a local runTune ends with: tune.csv
/// (rows in grid order), the best cell and best.model in plan.options.outDir. An incomplete
/// plan is an Invalid error naming the missing and failed cells (`collection` still filled).
Result<TuneResult> collectTunePlan(const std::string& dir, TuneCollection* collection = nullptr,
                                   Progress* progress = nullptr);

// --- batch scoring (predict over a dataset) ---------------------------------------------------

/// One task per cloud: score it with the model and write the scored cloud.
struct ScorePlan {
  std::string model;                   ///< the model file (absolute once written)
  std::vector<TuneCloud> clouds;       ///< id and path of each cloud to score
  std::string outDir;                  ///< scored clouds <id>.ply and summary.json / summary.csv
  std::string dataset, split, subset;  ///< provenance, when the clouds came from a manifest
  double threshold = 0;                ///< decision value at or above which a point is peduncle
  SlurmOptions slurm;
};
/// Writes DIR/plan.json and DIR/predict.sbatch (one task per cloud). outDir empty = DIR/scored.
Status writeScorePlan(const std::string& dir, ScorePlan plan);
Result<ScorePlan> readScorePlan(const std::string& dir);

/// One scored cloud. The AUC fields are NaN when the cloud has no labelled points.
struct ScoredCloudSummary {
  std::string id, scored;  ///< the cloud's id and its scored file
  std::size_t inputPoints = 0, points = 0, predictedPeduncle = 0;
  std::size_t labelled = 0, positives = 0;  ///< labelled points scored, peduncle among them
  double aucPr = 0, averagePrecision = 0, seconds = 0;
};
/// Scores cloud `index` of the plan into plan.outDir/<id>.ply (score and predicted fields, as
/// `peduncle predict` writes) and writes DIR/cells/<index>.json and its labelled scores.
Result<ScoredCloudSummary> runScorePlanCell(const std::string& dir, std::size_t index,
                                            Progress* progress = nullptr);

struct ScoreCollection {
  ScorePlan plan;
  PlanStatus status;
  std::vector<ScoredCloudSummary> clouds;  ///< the done ones, in plan order
  /// Over every labelled point of every done cloud (NaN when none).
  double aucPr = 0, averagePrecision = 0;
  std::size_t labelled = 0, positives = 0;
};
/// Reads the cells; when all are done writes plan.outDir/summary.json and summary.csv (one
/// line per cloud). Incomplete: an Invalid error naming the missing and failed clouds.
Result<ScoreCollection> collectScorePlan(const std::string& dir,
                                         ScoreCollection* partial = nullptr);

// --- Slurm -------------------------------------------------------------------------------------

/// Whether `program` is an executable on the PATH.
bool onPath(const std::string& program);
/// Runs `sbatch --parsable [--array=ARRAY] SCRIPT` and returns the job id. `array` empty keeps
/// the script's own.
Result<std::string> submitBatchScript(const std::string& script, const std::string& array = {});
/// Polls squeue every `pollSeconds` until job `jobId` has no pending or running task (cancel is
/// honoured); then, when sacct answers, returns its per-task states ("1_3 FAILED"), else empty.
Result<std::vector<std::string>> waitForJob(const std::string& jobId, double pollSeconds = 5,
                                            Progress* progress = nullptr);

}  // namespace peduncle::core
