// peduncle reproduce: the paper's experiments (core::runExperiments) on a dataset with the
// paper's splits, written as a report (report.md + PNG figures) with the paper's numbers beside
// ours (ReproduceReport.cpp).

#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "ClassOptions.h"
#include "CliProgress.h"
#include "Commands.h"
#include "PlanCli.h"
#include "ReproduceReport.h"
#include "peduncle/core/eval/Experiments.h"
#include "peduncle/core/eval/ReproducePlan.h"
#include "peduncle/core/io/CloudIO.h"
#include "peduncle/core/io/Dataset.h"
#include "peduncle/core/pose/CloudCuts.h"

namespace peduncle::cli {

namespace {

struct ReproduceOptions {
  core::ExperimentsOptions experiments;
  ClassOptions classes;
  bool json = false;
  PlanFlags plan;  // one array task per experiment model (core/eval/ReproducePlan.h)
};

/// Section 7: each 50-50 model's cut poses on the test clouds that have truth files.
core::Result<std::vector<CutPoseRow>> cutPoseRows(const core::ExperimentsOptions& o,
                                                  const core::ExperimentsResult& r,
                                                  const ClassSetup& classes,
                                                  core::Progress* progress) {
  std::vector<CutPoseRow> rows;
  const auto fruit = classes.fruit();
  if (!fruit.ok())
    return rows;  // a schema without a fruit class: no cut poses to report
  auto d = core::loadManifest(o.manifest);
  if (!d.ok())
    return d.error();
  auto test = d.value().subset("50-50", "test");
  if (!test.ok())
    return test.error();
  for (const char* name : {"paper", "best"}) {
    const auto it = r.models.find(name);
    if (it == r.models.end())
      continue;
    auto model = core::Model::load(it->second);
    if (!model.ok())
      return model.error();
    CutPoseRow row;
    row.config = name;
    std::vector<core::PepperCutResult> results;
    core::CutPoseParams params;
    params.cutDistance = d.value().cutDistance;
    params.peduncleLabel = o.roles.target;
    params.fruitLabel = fruit.value();
    for (const auto* c : test.value()) {
      if (c->resolvedTruth.empty())
        continue;
      reportProgress(progress, 0.99, std::string("Cut poses ") + name + " " + c->id);
      auto cloud = core::readCloud(c->resolvedPath, classes.read());
      if (!cloud.ok())
        return cloud.error();
      auto truth = core::readTruth(c->resolvedTruth);
      if (!truth.ok())
        return truth.error();
      auto cuts = core::cutPoses(model.value(), nullptr, cloud.value().cloud, c->resolvedPath,
                                 params, core::FruitSource::Labels);
      if (!cuts.ok())
        return cuts.error();
      core::placeTruthCuts(truth.value(), params.cutDistance);
      for (auto& res : core::evaluateCuts(cuts.value().peppers, truth.value()))
        results.push_back(res);
      ++row.clouds;
    }
    row.summary = core::summariseCuts(results);
    rows.push_back(row);
  }
  return rows;
}

/// The end of a run, local or collected: the cut poses, report.md and its figures.
int finishReproduce(const core::ExperimentsOptions& options, const ClassSetup& classes,
                    const core::ExperimentsResult& result,
                    std::chrono::steady_clock::time_point start, CliProgress& bar, bool json) {
  auto cuts = cutPoseRows(options, result, classes, &bar.progress());
  if (!cuts.ok())
    return failInput(cuts.error());
  auto report = writeReproduceReport(options, result, cuts.value(), start);
  if (!report.ok())
    return failInput(report.error());
  if (json)
    std::cout << report.value().dump() << "\n";
  else
    std::printf("wrote %s/report.md and its figures in %.0f s\n", options.workDir.c_str(),
                report.value()["seconds"].get<double>());
  return kExitOk;
}

int runReproduce(const ReproduceOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  int exitCode = kExitOk;
  const auto classes = o.classes.resolveOrReport("reproduce", o.experiments.manifest, {}, exitCode);
  if (!classes)
    return exitCode;
  core::ExperimentsOptions experiments = o.experiments;
  experiments.roles = classes->roles;
  experiments.labelNames = classes->names();
  experiments.schema = classes->schema;
  CliProgress bar(o.json);
  // libsvm prints "WARNING: reaching max number of iterations" straight to stderr for slow
  // linear fits; the fits still finish and are reported.
  auto result = core::runExperiments(experiments, &bar.progress());
  if (!result.ok())
    return failInput(result.error());
  return finishReproduce(experiments, *classes, result.value(), start, bar, o.json);
}

/// reproduce --plan DIR [--cell K] | --collect DIR.
int runReproducePlan(const ReproduceOptions& o) {
  const PlanFlags& f = o.plan;
  if (const auto why = f.misuse(); !why.empty()) {
    std::cerr << "peduncle reproduce: " << why << "\n";
    return kExitUsage;
  }
  if (f.cell >= 0) {
    CliProgress bar(true);
    const auto k = static_cast<std::size_t>(f.cell);
    auto r = core::runReproducePlanTask(f.plan, k, &bar.progress());
    if (!r.ok())
      return failInput(r.error());
    const auto task = core::experimentTasks()[k];
    if (o.json)
      std::cout << nlohmann::ordered_json{{"model", k},
                                          {"name", task.name},
                                          {"split", task.split},
                                          {"seconds", r.value().seconds}}
                       .dump()
                << "\n";
    else
      std::cout << "model " << k << " (" << task.name << " " << task.split << ") in "
                << r.value().seconds << " s\n";
    return kExitOk;
  }
  if (!f.collect.empty()) {
    const auto start = std::chrono::steady_clock::now();
    CliProgress bar(o.json);
    if (const int code = waitForPlanJob(f, &bar.progress()); code != kExitOk)
      return code;
    core::ReproduceCollection c;
    auto r = core::collectReproducePlan(f.collect, &c);
    if (!r.ok()) {
      if (c.status.tasks == 0 || c.status.complete())
        return failInput(r.error());
      return reportIncompletePlan(f, f.collect, c.status, r.error(), o.json);
    }
    if (o.plan.resubmit)
      std::cerr << "peduncle reproduce: every model is done, nothing to resubmit\n";
    // The report's time: the tasks' compute time, then this collect's.
    const auto tasks = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(r.value().seconds));
    int exitCode = kExitOk;
    const auto classes =
        o.classes.resolveOrReport("reproduce", c.plan.options.manifest, {}, exitCode);
    if (!classes)
      return exitCode;
    return finishReproduce(c.plan.options, *classes, r.value(), start - tasks, bar, o.json);
  }
  if (o.experiments.manifest.empty()) {
    std::cerr << "peduncle reproduce: --dataset is required\n";
    return kExitUsage;
  }
  int exitCode = kExitOk;
  const auto classes = o.classes.resolveOrReport("reproduce", o.experiments.manifest, {}, exitCode);
  if (!classes)
    return exitCode;
  if (classes->explicitRoles || !classes->names().empty()) {
    // A plan's tasks run from plan.json, which records no classes yet.
    std::cerr << "peduncle reproduce: --plan runs the paper's classes only; --target/--ignore "
                 "and a dataset's own classes need a local run\n";
    return kExitUsage;
  }
  core::ReproducePlan plan;
  plan.options = o.experiments;
  plan.slurm = f.slurm;
  if (auto st = core::writeReproducePlan(f.plan, plan); !st.ok())
    return failInput(st.error());
  return reportPlanWritten(f, core::experimentTasks().size(), o.json);
}

int runReproduceMode(const ReproduceOptions& o) {
  if (o.plan.any())
    return runReproducePlan(o);
  if (o.experiments.manifest.empty() || o.experiments.workDir.empty()) {
    std::cerr << "peduncle reproduce: --dataset and --report are required (or --plan DIR, "
                 "--collect DIR)\n";
    return kExitUsage;
  }
  return runReproduce(o);
}

}  // namespace

void addReproduceCommand(CLI::App& app, Runner& run) {
  auto opts = std::make_shared<ReproduceOptions>();
  auto* sub = app.add_subcommand("reproduce",
                                 "Run the paper's experiments on a dataset with its 50-50 and "
                                 "79-21 splits; write report.md and figures");
  sub->add_option("--dataset", opts->experiments.manifest, "manifest with the paper's splits");
  sub->add_option("--report", opts->experiments.workDir,
                  "output folder (with --plan: where --collect writes, default the plan folder)");
  sub->add_option("--max-samples", opts->experiments.maxSamples,
                  "training sample per model (default 6000)");
  sub->add_option("--selection-samples", opts->experiments.selectionSamples,
                  "training sample per model-selection fit (default 2000)");
  sub->add_option("--selection-gammas", opts->experiments.selectionGammas,
                  "model selection: gamma values instead of the paper's sweep")
      ->delimiter(',');
  sub->add_option("--selection-Cs", opts->experiments.selectionCs,
                  "model selection: C values instead of the paper's sweep")
      ->delimiter(',');
  opts->classes.add(sub, "what every model learns to find");
  sub->add_flag("--json", opts->json, "print every number of the report as one JSON object");
  opts->plan.add(sub, "reproduce", "model", "report.md and its figures");
  sub->callback([&run, opts] { run = [opts] { return runReproduceMode(*opts); }; });
}

}  // namespace peduncle::cli
