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
/// Threads of one task: SLURM_CPUS_PER_TASK when Slurm runs it, else `planned` (at least 1).
int taskThreads(int planned);

/// [{"id", "path"}, ...] and back (throws on a malformed list; the caller names the field).
nlohmann::ordered_json cloudsToJson(const std::vector<TuneCloud>& clouds);
std::vector<TuneCloud> cloudsFromJson(const nlohmann::json& list);
/// Each cloud's file exists; its path made absolute.
Status absoluteClouds(std::vector<TuneCloud>& clouds);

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
