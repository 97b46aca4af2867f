#pragma once

// The command line of a plan for a cluster, shared by tune, predict, reproduce and cutpose
// (core/eval/SweepPlan.h): --plan DIR, --cell K, --collect DIR, --resubmit, --submit, --wait
// and the Slurm overrides, and how each mode reports.

#include <CLI/CLI.hpp>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "peduncle/core/base/Progress.h"
#include "peduncle/core/eval/SweepPlan.h"

namespace peduncle::cli {

struct PlanFlags {
  std::string plan, collect, wait;
  long long cell = -1;
  bool resubmit = false, submit = false;
  core::SlurmOptions slurm;

  /// Adds the "cluster" option group: `kind` is the command ("reproduce"), `what` a task
  /// ("model"), `outputs` what collect writes ("report.md and its figures").
  void add(CLI::App* sub, const std::string& kind, const std::string& what,
           const std::string& outputs);
  /// Whether any plan flag was given.
  bool any() const;
  /// The usage error of flags that do not go together, or empty.
  std::string misuse() const;
  /// DIR/<kind>.sbatch, absolute, of the plan in `dir`.
  std::string script(const std::string& dir) const;

  std::string kind, what;
};

/// After a plan was written into flags.plan: submits it with --submit, then prints where it is
/// and what comes next (`detail` after the task count, " x 3 folds"), or one JSON object with
/// `extra`'s fields first. Returns the exit code.
int reportPlanWritten(const PlanFlags& flags, std::size_t tasks, bool json,
                      nlohmann::ordered_json extra = nlohmann::ordered_json::object(),
                      const std::string& detail = {});

/// --collect's --wait JOBID, when given: waits for the job. Returns kExitOk or the failure's.
int waitForPlanJob(const PlanFlags& flags, core::Progress* progress);

/// An incomplete collect: names the missing and failed tasks on stderr, prints the resubmit
/// line (--resubmit) or one JSON object (--json, with `extra`'s fields), and submits the line
/// with --resubmit --submit. Returns kExitBadInput (or the submit's failure).
int reportIncompletePlan(const PlanFlags& flags, const std::string& dir,
                         const core::PlanStatus& status, const core::Error& error, bool json,
                         nlohmann::ordered_json extra = nlohmann::ordered_json::object());

}  // namespace peduncle::cli
