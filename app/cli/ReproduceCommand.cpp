// peduncle reproduce: the paper's experiments (core::runExperiments) on a dataset with the
// paper's splits, written as a report (report.md + PNG figures) with the paper's numbers beside
// ours (ReproduceReport.cpp).

#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>

#include "CliProgress.h"
#include "Commands.h"
#include "ReproduceReport.h"
#include "peduncle/core/eval/Experiments.h"

namespace peduncle::cli {

namespace {

struct ReproduceOptions {
  core::ExperimentsOptions experiments;
  bool json = false;
};

int runReproduce(const ReproduceOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  CliProgress bar(o.json);
  // libsvm prints "WARNING: reaching max number of iterations" straight to stderr for slow
  // linear fits; the fits still finish and are reported.
  auto result = core::runExperiments(o.experiments, &bar.progress());
  if (!result.ok())
    return failInput(result.error());
  auto json = writeReproduceReport(o.experiments, result.value(), start);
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
  sub->add_flag("--json", opts->json, "print every number of the report as one JSON object");
  sub->callback([&run, opts] { run = [opts] { return runReproduce(*opts); }; });
}

}  // namespace peduncle::cli
