#include <algorithm>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>

#include "ClassOptions.h"
#include "CliProgress.h"
#include "CloudSelection.h"
#include "Commands.h"
#include "PipelineOptions.h"
#include "peduncle/core/detector/Detector.h"
#include "peduncle/core/eval/Evaluate.h"
#include "peduncle/plot/PrChart.h"

namespace peduncle::cli {

namespace {

struct EvaluateOptions {
  std::string model;
  CloudSelection clouds;
  std::string by;
  std::string report;
  PreprocessFlags pre;
  ClassOptions classes;
  bool json = false;
};

nlohmann::ordered_json summaryJson(const core::EvaluationSummary& s) {
  nlohmann::ordered_json j;
  j["auc_pr"] = s.curve.aucPr;
  j["average_precision"] = s.curve.averagePrecision;
  j["points"] = s.points;
  j["positives"] = s.positives;
  j["best_f1"] = s.curve.bestF1;
  j["threshold_at_best_f1"] = s.curve.thresholdAtBestF1;
  return j;
}

int runEvaluate(const EvaluateOptions& o) {
  CliProgress bar(o.json);
  auto model = core::Model::load(o.model);
  if (!model.ok())
    return failInput(model.error());
  const auto& m = model.value();
  core::PreprocessConfig pre = m.preprocess;
  if (auto why = o.pre.apply(pre); !why.empty()) {
    std::cerr << "peduncle evaluate: " << why << "\n";
    return kExitUsage;
  }
  auto selected = o.clouds.resolve();
  if (!selected.ok())
    return CloudSelection::fail("evaluate", selected.error());
  const auto& clouds = selected.value();
  if ((o.by == "colour" || o.by == "trip") && o.clouds.dataset.empty()) {
    std::cerr << "peduncle evaluate: --by " << o.by << " needs --dataset (the manifest has the "
              << o.by << " of each cloud)\n";
    return kExitUsage;
  }
  std::vector<core::EvaluationInput> inputs;
  for (const auto& c : clouds)
    inputs.push_back({c.path, core::evaluationGroup(o.by, c.id, c.colour, c.trip)});
  // The classes the model was trained with, unless --target/--ignore say otherwise; the ids
  // are read with the dataset's schema (or a labels.json beside the clouds).
  int exitCode = kExitOk;
  const auto setup = o.classes.resolveOrReport("evaluate", o.clouds, exitCode);
  if (!setup)
    return exitCode;
  core::ClassRoles roles = m.roles();
  if (o.classes.given()) {
    roles = setup->roles;
    if (roles.target != m.positiveLabel)
      std::cerr << "peduncle evaluate: warning: --target " << setup->schema->nameOf(roles.target)
                << " is not the class the model was trained to find ("
                << m.className(m.positiveLabel) << ")\n";
  }
  auto evaluation = core::evaluateModel(m, inputs, pre, &bar.progress(), &roles, setup->read());
  if (!evaluation.ok())
    return failInput(evaluation.error());
  const core::ModelEvaluation& ev = evaluation.value();
  nlohmann::ordered_json j = summaryJson(ev.overall);
  // The classes scored, when they are not the paper's peduncle against pepper and other plant.
  if (!m.labelNames.empty() || !roles.ignored.empty() || o.classes.given()) {
    j["target"] = m.className(roles.target);
    j["ignore"] = nlohmann::ordered_json::array();
    for (uint32_t id : roles.ignored)
      j["ignore"].push_back(m.className(id));
  }
  const auto& groupSummaries = ev.groups;
  if (!o.by.empty()) {
    j["groups"] = nlohmann::ordered_json::object();
    for (const auto& [name, s] : groupSummaries)
      j["groups"][name] = summaryJson(s);
  }
  if (!o.report.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(o.report, ec);
    if (ec)
      return failInput(o.report + ": cannot create the report folder: " + ec.message());
    if (auto st = core::writePrCsv(o.report + "/pr.csv", ev.overall.curve); !st.ok())
      return failInput(st.error());
    std::vector<plot::PrSeries> series{{"all", &ev.overall.curve}};
    for (const auto& [name, s] : groupSummaries)
      series.push_back({name, &s.curve});
    if (auto st = plot::renderPrChart(o.report + "/pr.png",
                                      "Peduncle precision-recall (" +
                                          std::filesystem::path(o.model).filename().string() + ")",
                                      series);
        !st.ok())
      return failInput(st.error());
  }
  if (o.json) {
    std::cout << j.dump() << "\n";
    return kExitOk;
  }
  const std::string targetName = m.className(roles.target);
  auto line = [&targetName](const std::string& name, const core::EvaluationSummary& s) {
    std::cout << std::left << std::setw(28) << name << std::right << std::fixed
              << std::setprecision(4) << " AUC-PR (trapezoid) " << s.curve.aucPr << "  AP "
              << s.curve.averagePrecision << "  best F1 " << s.curve.bestF1 << " at "
              << s.curve.thresholdAtBestF1 << "  (" << s.points << " points, " << s.positives << " "
              << targetName << ")\n";
  };
  line("all", ev.overall);
  for (const auto& [name, s] : groupSummaries)
    line("  " + name, s);
  if (!o.report.empty())
    std::cout << "wrote " << o.report << "/pr.csv and pr.png\n";
  return kExitOk;
}

}  // namespace

void addEvaluateCommand(CLI::App& app, Runner& run) {
  auto opts = std::make_shared<EvaluateOptions>();
  auto* sub = app.add_subcommand(
      "evaluate", "Precision-recall of a model on labelled clouds: AUC (trapezoid) and AP");
  sub->add_option("--model", opts->model, "model file")->required();
  opts->clouds.add(sub, "test");
  sub->add_option("--by", opts->by, "also report per group: colour, trip (with --dataset) or cloud")
      ->check(CLI::IsMember({"colour", "trip", "cloud"}));
  sub->add_option("--report", opts->report, "folder for pr.csv and pr.png");
  opts->pre.add(sub);
  opts->classes.add(sub, "default: the class the model was trained to find");
  sub->add_flag("--json", opts->json, "print one JSON object to stdout");
  sub->callback([&run, opts] { run = [opts] { return runEvaluate(*opts); }; });
}

}  // namespace peduncle::cli
