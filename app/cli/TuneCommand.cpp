#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "ClassOptions.h"
#include "CliProgress.h"
#include "CloudSelection.h"
#include "Commands.h"
#include "PipelineOptions.h"
#include "peduncle/core/detector/NamedConfig.h"
#include "peduncle/core/eval/SweepPlan.h"
#include "peduncle/core/eval/Tune.h"
#include "peduncle/core/io/Dataset.h"
#include "peduncle/plot/Heatmap.h"

namespace peduncle::cli {

namespace {

struct TuneCliOptions {
  std::string out;
  CloudSelection clouds;
  ClassOptions classes;
  bool validate = false;
  std::string config = "paper";
  std::string kernels = "linear,rbf,poly";
  std::string grid = "paper";
  std::vector<double> gammas, Cs;
  std::vector<int> degrees;
  int folds = 3, threads = 0;
  std::size_t maxSamples = 0;
  uint32_t seed = 1;
  PreprocessFlags pre;
  FeatureFlags feat;
  bool standardise = false, balance = false, json = false;
  // A plan for a cluster (core/eval/SweepPlan.h).
  std::string plan, collect, wait;
  long long cell = -1;
  bool resubmit = false, submit = false;
  core::SlurmOptions slurm;
};

nlohmann::ordered_json bestJson(const core::TuneResult& res,
                                const std::vector<core::TuneCell>& cells,
                                const core::TuneOptions& t) {
  nlohmann::ordered_json j;
  j["kernel"] = core::kernelName(res.best.kernel);
  j["gamma"] = res.best.gamma;
  j["C"] = res.best.C;
  j["degree"] = res.best.degree;
  j["mean_auc_pr"] = res.bestMeanAucPr;
  j["mean_average_precision"] = res.bestMeanAveragePrecision;
  j["cells"] = cells.size();
  j["rows"] = res.rows.size();
  j["resumed_rows"] = res.resumed;
  j["folds"] = core::tuneFolds(t);
  j["best_model"] = res.bestModelPath;
  return j;
}

void printBest(const core::TuneResult& res, const nlohmann::ordered_json& j,
               const std::string& out) {
  std::cout << "best: " << j["kernel"].get<std::string>() << " gamma " << res.best.gamma << " C "
            << res.best.C << ": mean validation AUC " << res.bestMeanAucPr << ", AP "
            << res.bestMeanAveragePrecision << " (" << res.rows.size() << " fits, " << res.resumed
            << " resumed)\nwrote " << out << "/tune.csv, heatmap.png, best.model\n";
}

/// The end of a sweep, local or collected: the heat maps into `out`, then the best cell as JSON
/// or text.
int reportTune(const core::TuneResult& res, const core::TuneOptions& t, const std::string& out,
               bool json) {
  if (auto st = plot::renderTuneHeatmaps(out + "/heatmap.png", t.cells, res.rows, res.best);
      !st.ok())
    return failInput(st.error());
  auto j = bestJson(res, t.cells, t);
  if (json)
    std::cout << j.dump() << "\n";
  else
    printBest(res, j, out);
  return kExitOk;
}

/// `tune --plan DIR --cell K`: one cell of the plan into DIR/cells/K.json.
int runPlanCell(const TuneCliOptions& o) {
  CliProgress bar(true);
  auto r = core::runTunePlanCell(o.plan, static_cast<std::size_t>(o.cell), &bar.progress());
  if (!r.ok())
    return failInput(r.error());
  const auto& c = r.value();
  nlohmann::ordered_json j;
  j["cell"] = o.cell;
  j["folds"] = c.rows.size();
  j["features_computed"] = c.featuresComputed;
  j["seconds"] = c.seconds;
  if (o.json) {
    std::cout << j.dump() << "\n";
  } else {
    std::cout << "cell " << o.cell << ": " << c.rows.size() << " folds in " << c.seconds
              << " s, mean validation AUC ";
    double sum = 0;
    for (const auto& row : c.rows)
      sum += row.aucPr;
    std::cout << (c.rows.empty() ? 0.0 : sum / double(c.rows.size())) << "\n";
  }
  return kExitOk;
}

/// `tune --collect DIR [--wait JOB] [--resubmit [--submit]]`.
int runCollect(const TuneCliOptions& o) {
  CliProgress bar(o.json);
  if (!o.wait.empty()) {
    auto states = core::waitForJob(o.wait, 2.0, &bar.progress());
    if (!states.ok())
      return failInput(states.error().rephrased("", "--wait: " + states.error().reason));
    for (const auto& s : states.value())
      std::cerr << "peduncle tune: job " << s << "\n";
  }
  core::TuneCollection collection;
  auto r = core::collectTunePlan(o.collect, &collection, &bar.progress());
  const std::string sbatch =
      collection.plan.options.cells.empty()
          ? std::string()
          : (std::filesystem::absolute(o.collect) / "tune.sbatch").lexically_normal().string();
  if (!r.ok()) {
    if (collection.status.tasks == 0 || collection.status.complete())
      return failInput(r.error());  // the plan itself, or the final fit
    const auto& st = collection.status;
    std::cerr << "peduncle tune: " << r.error().message() << " (" << st.done.size() << " of "
              << st.tasks << " cells done)\n";
    if (o.json) {
      nlohmann::ordered_json j;
      j["cells"] = st.tasks;
      j["done"] = st.done;
      j["missing"] = st.missing;
      j["failed"] = st.failed;
      j["resubmit"] = st.resubmitCommand(sbatch);
      std::cout << j.dump() << "\n";
    } else if (o.resubmit) {
      std::cout << st.resubmitCommand(sbatch) << "\n";
    } else {
      std::cerr << "peduncle tune: `peduncle tune --collect " << o.collect
                << " --resubmit` prints the sbatch line for them\n";
    }
    if (o.resubmit && o.submit) {
      std::vector<std::size_t> again = st.missing;
      again.insert(again.end(), st.failed.begin(), st.failed.end());
      auto job = core::submitBatchScript(sbatch, core::arrayRanges(again));
      if (!job.ok())
        return failInput(job.error());
      std::cerr << "peduncle tune: submitted job " << job.value() << "\n";
      std::cout << job.value() << "\n";
    }
    return kExitBadInput;
  }
  const auto& res = r.value();
  const auto& t = collection.plan.options;
  if (const int code = reportTune(res, t, t.outDir, o.json); code != kExitOk)
    return code;
  if (o.resubmit)
    std::cerr << "peduncle tune: every cell is done, nothing to resubmit\n";
  return kExitOk;
}

int runTuneCommand(const TuneCliOptions& o) {
  core::TuneOptions t;
  // The named configuration's preprocessing, features and scaling; explicit flags override.
  const auto named = core::namedConfig(o.config).value();
  t.preprocess = named.preprocess;
  t.features = named.features;
  t.standardise = named.train.standardise || o.standardise;
  for (const std::string& why : {o.pre.apply(t.preprocess), o.feat.apply(t.features)})
    if (!why.empty()) {
      std::cerr << "peduncle tune: " << why << "\n";
      return kExitUsage;
    }
  std::vector<core::Kernel> kernels;
  std::stringstream ks(o.kernels);
  std::string k;
  while (std::getline(ks, k, ',')) {
    auto kernel = core::kernelFromName(k);
    if (!kernel.ok()) {
      std::cerr << "peduncle tune: --kernels: " << kernel.error().reason << "\n";
      return kExitUsage;
    }
    kernels.push_back(kernel.value());
  }
  if (!o.gammas.empty() || !o.Cs.empty() || !o.degrees.empty())
    t.cells = core::customGrid(kernels, o.gammas, o.Cs, o.degrees);
  else
    t.cells = o.grid == "libsvm" ? core::libsvmGrid(kernels) : core::paperGrid(kernels);
  auto selected = o.clouds.resolve();
  if (!selected.ok())
    return CloudSelection::fail("tune", selected.error());
  for (const auto& c : selected.value())
    t.train.push_back({c.id, c.path});
  int exitCode = kExitOk;
  const auto classes = o.classes.resolveOrReport("tune", o.clouds, exitCode);
  if (!classes)
    return exitCode;
  t.roles = classes->roles;
  t.labelNames = classes->names();
  t.schema = classes->schema;
  if (!o.plan.empty() && (classes->explicitRoles || !t.labelNames.empty())) {
    // A plan's cells run from plan.json, which records no classes yet.
    std::cerr << "peduncle tune: --plan runs the paper's classes only; --target/--ignore and "
                 "a dataset's own classes need a local run\n";
    return kExitUsage;
  }
  if (o.validate) {
    if (o.clouds.dataset.empty()) {
      std::cerr << "peduncle tune: --validate needs --dataset and --split\n";
      return kExitUsage;
    }
    auto d = core::loadManifest(o.clouds.dataset);
    auto test = d.value().subset(o.clouds.split, "test");
    if (!test.ok())
      return failInput(test.error());
    for (const auto* c : test.value())
      t.validation.push_back({c->id, c->resolvedPath});
  }
  t.folds = o.folds;
  t.threads = o.threads;
  t.maxSamples = o.maxSamples;
  t.seed = o.seed;
  t.balance = o.balance;
  t.outDir = o.out;
  if (!o.plan.empty()) {
    core::TunePlan plan;
    plan.options = t;
    plan.dataset = o.clouds.dataset;
    plan.split = o.clouds.split;
    plan.slurm = o.slurm;
    if (auto st = core::writeTunePlan(o.plan, plan); !st.ok()) {
      if (!st.error().file.empty())
        return failInput(st.error());
      return failInput(st.error().rephrased("", o.plan + ": " + st.error().reason));
    }
    const auto script =
        (std::filesystem::absolute(o.plan) / "tune.sbatch").lexically_normal().string();
    nlohmann::ordered_json j;
    j["plan"] = (std::filesystem::absolute(o.plan) / "plan.json").lexically_normal().string();
    j["script"] = script;
    j["cells"] = t.cells.size();
    j["folds"] = core::tuneFolds(t);
    if (o.submit) {
      auto job = core::submitBatchScript(script);
      if (!job.ok())
        return failInput(job.error());
      j["job"] = job.value();
    }
    if (o.json) {
      std::cout << j.dump() << "\n";
    } else {
      std::cout << "wrote " << j["plan"].get<std::string>() << " (" << t.cells.size() << " cells x "
                << core::tuneFolds(t) << " folds) and " << script << "\n";
      if (o.submit)
        std::cout << "submitted job " << j["job"].get<std::string>()
                  << "\nthen: peduncle tune --collect " << o.plan << " --wait "
                  << j["job"].get<std::string>() << "\n";
      else
        std::cout << "next: sbatch " << script << "   (or: peduncle tune --plan " << o.plan
                  << " --cell K, for K in 0.." << t.cells.size() - 1
                  << ")\nthen: peduncle tune --collect " << o.plan << "\n";
    }
    return kExitOk;
  }
  CliProgress bar(o.json);
  auto r = core::runTune(t, &bar.progress());
  if (!r.ok()) {
    if (!r.error().file.empty())
      return failInput(r.error());
    return failInput(r.error().rephrased("", o.out + ": " + r.error().reason));
  }
  const auto& res = r.value();
  return reportTune(res, t, o.out, o.json);
}

/// Which mode the flags ask for: a local run, writing a plan, one cell, or collecting.
int runTuneMode(const TuneCliOptions& o) {
  const bool cell = o.cell >= 0;
  if (!o.collect.empty()) {
    if (!o.plan.empty() || cell) {
      std::cerr << "peduncle tune: --collect goes alone (not with --plan or --cell)\n";
      return kExitUsage;
    }
    if (o.submit && !o.resubmit) {
      std::cerr << "peduncle tune: with --collect, --submit needs --resubmit\n";
      return kExitUsage;
    }
    return runCollect(o);
  }
  if (o.resubmit || !o.wait.empty()) {
    std::cerr << "peduncle tune: --resubmit and --wait go with --collect DIR\n";
    return kExitUsage;
  }
  if (cell) {
    if (o.plan.empty()) {
      std::cerr << "peduncle tune: --cell needs --plan DIR\n";
      return kExitUsage;
    }
    return runPlanCell(o);
  }
  if (o.submit && o.plan.empty()) {
    std::cerr << "peduncle tune: --submit goes with --plan DIR (or --collect DIR --resubmit)\n";
    return kExitUsage;
  }
  if (o.plan.empty() && o.out.empty()) {
    std::cerr << "peduncle tune: --out is required (or --plan DIR, --collect DIR)\n";
    return kExitUsage;
  }
  return runTuneCommand(o);
}

}  // namespace

void addTuneCommand(CLI::App& app, Runner& run) {
  auto opts = std::make_shared<TuneCliOptions>();
  auto* sub = app.add_subcommand("tune",
                                 "Grid search over kernels x gamma x C with cross-validation "
                                 "grouped by cloud; writes tune.csv, heatmap.png, best.model");
  sub->add_option("--out", opts->out,
                  "output folder (rerun into it to resume); with --plan, where --collect writes "
                  "(default: the plan folder)");
  opts->clouds.add(sub, "train");
  opts->classes.add(sub, "what the grid's models learn to find");
  sub->add_option("--config", opts->config,
                  "features, preprocessing and scaling of paper (default) or best; the grid "
                  "replaces the kernel settings")
      ->check(CLI::IsMember({"paper", "best"}));
  sub->add_flag("--validate", opts->validate,
                "validate on the split's test clouds instead of folds");
  sub->add_option("--kernels", opts->kernels, "kernels to sweep (default linear,rbf,poly)");
  sub->add_option("--grid", opts->grid,
                  "paper (16 settings per kernel) or libsvm (grid.py's log2 ranges)")
      ->check(CLI::IsMember({"paper", "libsvm"}));
  sub->add_option("--gammas", opts->gammas, "explicit gamma values")->delimiter(',');
  sub->add_option("--Cs", opts->Cs, "explicit C values")->delimiter(',');
  sub->add_option("--degrees", opts->degrees, "poly degrees (default 3)")->delimiter(',');
  sub->add_option("--folds", opts->folds, "folds grouped by cloud, at least 2 (default 3)")
      ->check(CLI::Range(2, 1000));
  sub->add_option("--max-samples", opts->maxSamples, "cap fitting points per fit (stratified)");
  sub->add_option("--seed", opts->seed, "seed of folds and samples (default 1)");
  sub->add_option("--threads", opts->threads, "grid cells in parallel (default: all cores)");
  opts->feat.add(sub);
  opts->pre.add(sub);
  sub->add_flag("--standardise", opts->standardise, "standardise each feature");
  sub->add_flag("--balance", opts->balance, "class weights n/(2 n_class)");
  sub->add_flag("--json", opts->json, "print the best setting as one JSON object");
  auto* cluster = sub->add_option_group("cluster", "plan, run and collect the grid as array jobs");
  cluster->add_option("--plan", opts->plan,
                      "write DIR/plan.json and DIR/tune.sbatch (one array task per cell) "
                      "instead of running; with --cell, the plan to compute a cell of");
  cluster
      ->add_option("--cell", opts->cell,
                   "compute cell K of --plan DIR into DIR/cells/K.json "
                   "(the batch script passes $SLURM_ARRAY_TASK_ID)")
      ->check(CLI::NonNegativeNumber);
  cluster->add_option("--collect", opts->collect,
                      "merge DIR/cells into tune.csv, heatmap.png and best.model; names missing "
                      "and failed cells (exit 2)");
  cluster->add_flag("--resubmit", opts->resubmit,
                    "with --collect: print the sbatch --array line for the missing and failed "
                    "cells (with --submit: run it)");
  cluster->add_flag("--submit", opts->submit,
                    "with --plan: run sbatch on the script and print the job id");
  cluster->add_option("--wait", opts->wait,
                      "with --collect: first wait for Slurm job JOBID to finish (squeue)");
  cluster
      ->add_option("--cpus-per-task", opts->slurm.cpusPerTask,
                   "threads of one cell's task (folds in parallel; default 1)")
      ->check(CLI::PositiveNumber);
  cluster->add_option("--time", opts->slurm.time,
                      "Slurm --time per task (default: an estimate from the clouds' sizes)");
  cluster->add_option("--mem", opts->slurm.memMb,
                      "Slurm --mem per task in MB (default: an estimate)");
  cluster->add_option("--max-parallel", opts->slurm.maxParallel,
                      "at most N tasks at once (the array's %N)");
  cluster->add_option("--job-name", opts->slurm.jobName, "Slurm job name (default peduncle-tune)");
  cluster->add_option("--sbatch", opts->slurm.extra,
                      "a further #SBATCH option, e.g. --sbatch=--partition=long (repeatable)");
  sub->callback([&run, opts] { run = [opts] { return runTuneMode(*opts); }; });
}

}  // namespace peduncle::cli
