#pragma once

// What every kind of plan (tune, reproduce, predict, cutpose) shares: the folder's layout,
// the batch script, the cell files' plumbing and the commands run for Slurm.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "peduncle/core/base/Error.h"
#include "peduncle/core/eval/SweepPlan.h"

namespace peduncle::core::detail {

/// `s` as one shell word (quoted only when it needs to be).
std::string shellQuote(const std::string& s);
/// `path` absolute and normalised (tasks may start in another folder, on another machine).
std::string absolutePath(const std::string& path);
/// What a cell file stores of the plan it was computed for.
uint64_t planFingerprint(const std::string& planText);
std::string fingerprintText(uint64_t id);
/// Creates DIR/cells and DIR/logs.
Status preparePlanFolder(const std::string& dir);
/// DIR/cells/<index>.json.
std::string cellPath(const std::string& dir, std::size_t index);
/// The Slurm batch script of a plan of `kind` ("tune") with `tasks` tasks; `what` names a
/// task in its comment ("cell", "model", "cloud").
std::string batchScript(const std::string& kind, const std::string& dir, std::size_t tasks,
                        const SlurmOptions& slurm, const TaskEstimate& estimate,
                        const std::string& what);
/// DIR/plan.json's text, checked to be a version-1 plan of `kind`.
Result<std::string> readPlanText(const std::string& dir, const std::string& kind);
std::string hostName();
std::string envOr(const char* name, const std::string& fallback);
/// A number that may be NaN (an AUC without positives): nlohmann writes NaN as null.
double numberOrNan(const nlohmann::json& v);
/// A grid cell and a tune row (one fold of a cell) as plans store them, and back (throws on a
/// malformed one).
nlohmann::ordered_json cellToJson(const TuneCell& cell);
TuneCell cellFromJson(const nlohmann::json& j);
nlohmann::ordered_json rowToJson(const TuneRow& row);
TuneRow rowFromJson(const nlohmann::json& j, const TuneCell& cell);
/// Threads of one task: SLURM_CPUS_PER_TASK when Slurm runs it, else `planned` (at least 1).
int taskThreads(int planned);

/// [{"id", "path"}, ...] and back (throws on a malformed list; the caller names the field).
nlohmann::ordered_json cloudsToJson(const std::vector<TuneCloud>& clouds);
std::vector<TuneCloud> cloudsFromJson(const nlohmann::json& list);
/// Each cloud's file exists; its path made absolute.
Status absoluteClouds(std::vector<TuneCloud>& clouds);

/// A plan read back for one of its tasks or for collecting: the folder (absolute), plan.json's
/// text (checked to be a version-1 plan of its kind) and the fingerprint its cell files carry.
struct PlanHead {
  std::string dir, text, fingerprint;
  std::string file() const { return dir + "/plan.json"; }
};
Result<PlanHead> readPlanHead(const std::string& dir, const std::string& kind);

/// A plan of one kind parsed from its head, with the head kept (every kind's cell and collect
/// start the same way: read, check, parse).
template <class Plan>
struct LoadedPlan {
  PlanHead head;
  Plan plan;
};
template <class Plan>
Result<LoadedPlan<Plan>> loadPlan(const std::string& dir, const std::string& kind,
                                  Result<Plan> (*parse)(const PlanHead&)) {
  auto head = readPlanHead(dir, kind);
  if (!head.ok())
    return head.error();
  auto plan = parse(head.value());
  if (!plan.ok())
    return plan.error();
  return LoadedPlan<Plan>{std::move(head).value(), std::move(plan).value()};
}

/// Writes DIR/plan.json ("version", "kind", then `body`'s fields, then "slurm": what the script
/// asks for and the estimate) and DIR/<kind>.sbatch with `tasks` tasks, each atomically.
Status writePlanFiles(const std::string& dir, const std::string& kind,
                      const nlohmann::ordered_json& body, std::size_t tasks, SlurmOptions slurm,
                      const TaskEstimate& estimate, const std::string& what);
/// The "slurm" object of a plan back into `slurm` (throws on a malformed one).
void readPlanSlurm(const nlohmann::json& plan, SlurmOptions& slurm);

/// Task `index` is one of the plan's `count` tasks, else an Invalid error naming plan.json.
Status checkTaskIndex(const PlanHead& head, std::size_t index, std::size_t count,
                      const std::string& what);

/// The cell file of one task: the header every kind writes (version, kind, plan fingerprint,
/// index, host, Slurm job), to which the task adds its fields.
struct TaskCell {
  TaskCell(const PlanHead& head, const std::string& kind, std::size_t index);
  std::string path;
  nlohmann::ordered_json json;
  /// Writes the failure into the cell file (so collect names it) and returns `e`; cancelled
  /// work writes nothing.
  Error fail(const Error& e);
  /// Writes the cell file with status ok.
  Status finish();
};

/// Collects every task 0..count-1 of the plan (collectTask for each) into a PlanStatus.
PlanStatus collectTasks(const PlanHead& head, std::size_t count, const std::string& what,
                        const std::function<bool(std::size_t, const nlohmann::json&)>& isThisTask,
                        const std::function<std::string(std::size_t, const nlohmann::json&)>& take);

/// Collects task `index` of a plan into `status`: missing when DIR/cells/<index>.json is not
/// there; failed (with the reason) when it is nested too deeply, damaged, of another plan than
/// `fingerprint`, not for this task (`isThisTask`, else "its file is for another `what`"),
/// reports a failure, or when `take` (given the parsed file) returns a reason or throws; else
/// done.
void collectTask(const std::string& dir, std::size_t index, const std::string& fingerprint,
                 const std::string& what,
                 const std::function<bool(const nlohmann::json&)>& isThisTask,
                 const std::function<std::string(const nlohmann::json&)>& take, PlanStatus& status);

struct CommandOutput {
  int status = -1;   ///< exit status, -1 when it could not run or was killed
  std::string text;  ///< stdout and stderr, trailing newlines dropped (at most 1 MiB)
};
/// Runs `command` through /bin/sh.
CommandOutput runCommand(const std::string& command);

}  // namespace peduncle::core::detail
