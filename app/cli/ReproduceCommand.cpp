// peduncle reproduce: the paper's experiments (core::runExperiments) on a dataset with the
// paper's splits, written as a report (report.md + PNG figures) with the paper's numbers beside
// ours (ReproduceReport.cpp).

#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>

#include "ClassOptions.h"
#include "CliProgress.h"
#include "Commands.h"
#include "ReproduceReport.h"
#include "peduncle/core/eval/Experiments.h"
#include "peduncle/core/io/CloudIO.h"
#include "peduncle/core/io/Dataset.h"
#include "peduncle/core/pose/CloudCuts.h"

namespace peduncle::cli {

namespace {

struct ReproduceOptions {
  core::ExperimentsOptions experiments;
  ClassOptions classes;
  bool json = false;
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
  auto cuts = cutPoseRows(experiments, result.value(), *classes, &bar.progress());
  if (!cuts.ok())
    return failInput(cuts.error());
  auto json = writeReproduceReport(experiments, result.value(), cuts.value(), start);
  if (!json.ok())
    return failInput(json.error());
  if (o.json)
    std::cout << json.value().dump() << "\n";
  else
    std::printf("wrote %s/report.md and its figures in %.0f s\n", o.experiments.workDir.c_str(),
                json.value()["seconds"].get<double>());
  return kExitOk;
}

}  // namespace

void addReproduceCommand(CLI::App& app, Runner& run) {
  auto opts = std::make_shared<ReproduceOptions>();
  auto* sub = app.add_subcommand("reproduce",
                                 "Run the paper's experiments on a dataset with its 50-50 and "
                                 "79-21 splits; write report.md and figures");
  sub->add_option("--dataset", opts->experiments.manifest, "manifest with the paper's splits")
      ->required();
  sub->add_option("--report", opts->experiments.workDir, "output folder")->required();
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
  sub->callback([&run, opts] { run = [opts] { return runReproduce(*opts); }; });
}

}  // namespace peduncle::cli
