#include "PlanCli.h"

#include <filesystem>
#include <iostream>

#include "Commands.h"

namespace peduncle::cli {

namespace {

std::string absolute(const std::string& path) {
  return std::filesystem::absolute(path).lexically_normal().string();
}

}  // namespace

void PlanFlags::add(CLI::App* sub, const std::string& kindName, const std::string& whatName,
                    const std::string& outputs) {
  kind = kindName;
  what = whatName;
  auto* g = sub->add_option_group("cluster", "plan, run and collect as a Slurm array job");
  g->add_option("--plan", plan,
                "write DIR/plan.json and DIR/" + kind + ".sbatch (one array task per " + what +
                    ") instead of running; with --cell, the plan to compute a " + what + " of");
  g->add_option("--cell", cell,
                "compute " + what + " K of --plan DIR into DIR/cells/K.json (the batch script " +
                    "passes $SLURM_ARRAY_TASK_ID)")
      ->check(CLI::NonNegativeNumber);
  g->add_option(
      "--collect", collect,
      "merge DIR/cells into " + outputs + "; names missing and failed " + what + "s (exit 2)");
  g->add_flag("--resubmit", resubmit,
              "with --collect: print the sbatch --array line for the missing and failed " + what +
                  "s (with --submit: run it)");
  g->add_flag("--submit", submit, "with --plan: run sbatch on the script and print the job id");
  g->add_option("--wait", wait, "with --collect: first wait for Slurm job JOBID (squeue)");
  g->add_option("--cpus-per-task", slurm.cpusPerTask, "threads of one task (default 1)")
      ->check(CLI::PositiveNumber);
  g->add_option("--time", slurm.time,
                "Slurm --time per task (default: an estimate from the clouds' sizes)");
  g->add_option("--mem", slurm.memMb, "Slurm --mem per task in MB (default: an estimate)");
  g->add_option("--max-parallel", slurm.maxParallel, "at most N tasks at once (the array's %N)");
  g->add_option("--job-name", slurm.jobName, "Slurm job name (default peduncle-" + kind + ")");
  g->add_option("--sbatch", slurm.extra,
                "a further #SBATCH option, e.g. --sbatch=--partition=long (repeatable)");
}

bool PlanFlags::any() const {
  return !plan.empty() || !collect.empty() || cell >= 0 || resubmit || submit || !wait.empty();
}

std::string PlanFlags::misuse() const {
  if (!collect.empty()) {
    if (!plan.empty() || cell >= 0)
      return "--collect goes alone (not with --plan or --cell)";
    if (submit && !resubmit)
      return "with --collect, --submit needs --resubmit";
    return {};
  }
  if (resubmit || !wait.empty())
    return "--resubmit and --wait go with --collect DIR";
  if (cell >= 0 && plan.empty())
    return "--cell needs --plan DIR";
  if (submit && plan.empty())
    return "--submit goes with --plan DIR (or --collect DIR --resubmit)";
  return {};
}

std::string PlanFlags::script(const std::string& dir) const {
  return absolute(dir + "/" + kind + ".sbatch");
}

int reportPlanWritten(const PlanFlags& f, std::size_t tasks, bool json, nlohmann::ordered_json j,
                      const std::string& detail) {
  const std::string script = f.script(f.plan);
  j["plan"] = absolute(f.plan + "/plan.json");
  j["script"] = script;
  j["tasks"] = tasks;
  if (f.submit) {
    auto job = core::submitBatchScript(script);
    if (!job.ok())
      return failInput(job.error());
    j["job"] = job.value();
  }
  if (json) {
    std::cout << j.dump() << "\n";
    return kExitOk;
  }
  std::cout << "wrote " << j["plan"].get<std::string>() << " (" << tasks << " " << f.what << "s"
            << detail << ") and " << script << "\n";
  if (f.submit)
    std::cout << "submitted job " << j["job"].get<std::string>() << "\nthen: peduncle " << f.kind
              << " --collect " << f.plan << " --wait " << j["job"].get<std::string>() << "\n";
  else
    std::cout << "next: sbatch " << script << "   (or: peduncle " << f.kind << " --plan " << f.plan
              << " --cell K, for K in 0.." << (tasks ? tasks - 1 : 0) << ")\nthen: peduncle "
              << f.kind << " --collect " << f.plan << "\n";
  return kExitOk;
}

int waitForPlanJob(const PlanFlags& f, core::Progress* progress) {
  if (f.wait.empty())
    return kExitOk;
  auto states = core::waitForJob(f.wait, 2.0, progress);
  if (!states.ok())
    return failInput(states.error().rephrased("", "--wait: " + states.error().reason));
  for (const auto& s : states.value())
    std::cerr << "peduncle " << f.kind << ": job " << s << "\n";
  return kExitOk;
}

int reportIncompletePlan(const PlanFlags& f, const std::string& dir, const core::PlanStatus& st,
                         const core::Error& error, bool json, nlohmann::ordered_json j) {
  const std::string script = f.script(dir);
  std::cerr << "peduncle " << f.kind << ": " << error.message() << " (" << st.done.size() << " of "
            << st.tasks << " " << f.what << "s done)\n";
  if (json) {
    // The command's own fields (`extra`) stay as they are.
    const nlohmann::ordered_json status{{"tasks", st.tasks},
                                        {"done", st.done},
                                        {"missing", st.missing},
                                        {"failed", st.failed},
                                        {"resubmit", st.resubmitCommand(script)}};
    for (const auto& [key, value] : status.items())
      if (!j.contains(key))
        j[key] = value;
    std::cout << j.dump() << "\n";
  } else if (f.resubmit) {
    std::cout << st.resubmitCommand(script) << "\n";
  } else {
    std::cerr << "peduncle " << f.kind << ": `peduncle " << f.kind << " --collect " << dir
              << " --resubmit` prints the sbatch line for them\n";
  }
  if (f.resubmit && f.submit) {
    std::vector<std::size_t> again = st.missing;
    again.insert(again.end(), st.failed.begin(), st.failed.end());
    auto job = core::submitBatchScript(script, core::arrayRanges(again));
    if (!job.ok())
      return failInput(job.error());
    std::cerr << "peduncle " << f.kind << ": submitted job " << job.value() << "\n";
    std::cout << job.value() << "\n";
  }
  return kExitBadInput;
}

}  // namespace peduncle::cli
