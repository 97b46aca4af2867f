#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "ClassOptions.h"
#include "CliProgress.h"
#include "CloudSelection.h"
#include "Commands.h"
#include "PipelineOptions.h"
#include "PlanCli.h"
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
  std::size_t screen = 0, screenKeep = 0;
  uint32_t seed = 1;
  PreprocessFlags pre;
  FeatureFlags feat;
  bool standardise = false, balance = false, json = false;
  PlanFlags cluster;  // a plan for a cluster (core/eval/SweepPlan.h)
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
  if (!res.refitted.empty()) {
    nlohmann::ordered_json screen;
    screen["samples"] = t.screenSamples;
    auto& kept = screen["refitted"] = nlohmann::ordered_json::array();
    for (const auto& c : res.refitted)
      kept.push_back({{"kernel", core::kernelName(c.kernel)},
                      {"gamma", c.gamma},
                      {"C", c.C},
                      {"degree", c.degree}});
    j["screening"] = screen;
  }
  j["best_model"] = res.bestModelPath;
  return j;
}

void printBest(const core::TuneResult& res, const nlohmann::ordered_json& j,
               const std::string& out) {
  std::cout << "best: " << j["kernel"].get<std::string>() << " gamma " << res.best.gamma << " C "
            << res.best.C << ": mean validation AUC " << res.bestMeanAucPr << ", AP "
            << res.bestMeanAveragePrecision << " (" << res.rows.size() << " fits, " << res.resumed
            << " resumed)\n";
  if (j.contains("screening"))
    std::cout << "screened: every cell on " << j["screening"]["samples"].get<std::size_t>()
              << " points a fold, the best " << j["screening"]["refitted"].size()
              << " cells again on the full sample (the others' rows in tune.csv are their "
                 "screening rows: max_samples says which)\n";
  std::cout << "wrote " << out << "/tune.csv, heatmap.png, best.model\n";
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
  auto r = core::runTunePlanCell(o.cluster.plan, static_cast<std::size_t>(o.cluster.cell),
                                 &bar.progress());
  if (!r.ok())
    return failInput(r.error());
  const auto& c = r.value();
  nlohmann::ordered_json j;
  j["cell"] = o.cluster.cell;
  j["folds"] = c.rows.size();
  j["features_computed"] = c.featuresComputed;
  j["seconds"] = c.seconds;
  if (o.json) {
    std::cout << j.dump() << "\n";
  } else {
    std::cout << "cell " << o.cluster.cell << ": " << c.rows.size() << " folds in " << c.seconds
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
  const PlanFlags& f = o.cluster;
  CliProgress bar(o.json);
  if (const int code = waitForPlanJob(f, &bar.progress()); code != kExitOk)
    return code;
  core::TuneCollection collection;
  auto r = core::collectTunePlan(f.collect, &collection, &bar.progress());
  if (!r.ok()) {
    if (collection.status.tasks == 0 || collection.status.complete())
      return failInput(r.error());  // the plan itself, or the final fit
    return reportIncompletePlan(f, f.collect, collection.status, r.error(), o.json,
                                {{"cells", collection.status.tasks}});
  }
  const auto& res = r.value();
  const auto& t = collection.plan.options;
  if (const int code = reportTune(res, t, t.outDir, o.json); code != kExitOk)
    return code;
  if (f.resubmit)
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
  if (!o.cluster.plan.empty() && (classes->explicitRoles || !t.labelNames.empty())) {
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
  t.screenSamples = o.screen;
  t.screenKeep = o.screenKeep;
  t.seed = o.seed;
  t.balance = o.balance;
  t.outDir = o.out;
  if (o.screen > 0 && o.maxSamples > 0 && o.screen >= o.maxSamples) {
    std::cerr << "peduncle tune: --screen " << o.screen << " must be below --max-samples "
              << o.maxSamples << " (the screening sample is the smaller one)\n";
    return kExitUsage;
  }
  if (!o.cluster.plan.empty() && o.screen > 0) {
    std::cerr << "peduncle tune: --screen runs here, not as a plan: a plan's cells are each "
                 "fitted on the full sample\n";
    return kExitUsage;
  }
  if (!o.cluster.plan.empty()) {
    core::TunePlan plan;
    plan.options = t;
    plan.dataset = o.clouds.dataset;
    plan.split = o.clouds.split;
    plan.slurm = o.cluster.slurm;
    if (auto st = core::writeTunePlan(o.cluster.plan, plan); !st.ok()) {
      if (!st.error().file.empty())
        return failInput(st.error());
      return failInput(st.error().rephrased("", o.cluster.plan + ": " + st.error().reason));
    }
    return reportPlanWritten(o.cluster, t.cells.size(), o.json,
                             {{"cells", t.cells.size()}, {"folds", core::tuneFolds(t)}},
                             " x " + std::to_string(core::tuneFolds(t)) + " folds");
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
  const PlanFlags& f = o.cluster;
  if (const auto why = f.misuse(); !why.empty()) {
    std::cerr << "peduncle tune: " << why << "\n";
    return kExitUsage;
  }
  if (!f.collect.empty())
    return runCollect(o);
  if (f.cell >= 0)
    return runPlanCell(o);
  if (f.plan.empty() && o.out.empty()) {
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
  sub->add_option("--screen", opts->screen,
                  "screen first: fit every cell on N points a fold, then only the best "
                  "--screen-keep cells on --max-samples; the best cell is the best of those "
                  "(successive halving; default 0: off)");
  sub->add_option("--screen-keep", opts->screenKeep,
                  "cells screening keeps (default max(3, cells / 8))");
  sub->add_option("--seed", opts->seed, "seed of folds and samples (default 1)");
  sub->add_option("--threads", opts->threads, "grid cells in parallel (default: all cores)");
  opts->feat.add(sub);
  opts->pre.add(sub);
  sub->add_flag("--standardise", opts->standardise, "standardise each feature");
  sub->add_flag("--balance", opts->balance, "class weights n/(2 n_class)");
  sub->add_flag("--json", opts->json, "print the best setting as one JSON object");
  opts->cluster.add(sub, "tune", "cell", "tune.csv, heatmap.png and best.model");
  sub->callback([&run, opts] { run = [opts] { return runTuneMode(*opts); }; });
}

}  // namespace peduncle::cli
