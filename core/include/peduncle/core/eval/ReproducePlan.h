#pragma once

// `peduncle reproduce` as a plan for a cluster (SweepPlan.h's folder layout): one array task
// per experiment model (experimentTasks()), each writing what the report needs into
// cells/K.json (the evaluation summaries with their curves, the sweep's rows, the speed), and a
// collect that rebuilds the ExperimentsResult a local runExperiments returns.

#include <cstddef>
#include <string>

#include "peduncle/core/base/Error.h"
#include "peduncle/core/base/Progress.h"
#include "peduncle/core/eval/Experiments.h"
#include "peduncle/core/eval/SweepPlan.h"

namespace peduncle::core {

struct ReproducePlan {
  ExperimentsOptions options;  ///< workDir: the report folder (shared cache and models inside)
  SlurmOptions slurm;
};

/// Writes DIR/plan.json and DIR/reproduce.sbatch (one task per experiment model). The dataset
/// is checked first (the same errors as a local run); an empty options.workDir means DIR.
Status writeReproducePlan(const std::string& dir, ReproducePlan plan);
Result<ReproducePlan> readReproducePlan(const std::string& dir);

/// Runs task `index` of the plan in DIR and writes DIR/cells/<index>.json atomically (a
/// failure is written there too; cancelled work writes nothing).
Result<ExperimentTaskResult> runReproducePlanTask(const std::string& dir, std::size_t index,
                                                  Progress* progress = nullptr);

struct ReproduceCollection {
  ReproducePlan plan;
  PlanStatus status;
};
/// Reads every task's cell and, when all are done, assembles the experiments' result
/// (assembleExperiments). Incomplete: an Invalid error naming the missing and failed models
/// (`collection` still filled).
Result<ExperimentsResult> collectReproducePlan(const std::string& dir,
                                               ReproduceCollection* collection = nullptr);

}  // namespace peduncle::core
