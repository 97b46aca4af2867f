// peduncle cutpose: per pepper, where to cut its peduncle (and, with --truth, how well).

#include <filesystem>
#include <iomanip>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>

#include "ClassOptions.h"
#include "CliProgress.h"
#include "CloudSelection.h"
#include "Commands.h"
#include "PipelineOptions.h"
#include "PlanCli.h"
#include "peduncle/core/base/AtomicFile.h"
#include "peduncle/core/cloud/LabelSchema.h"
#include "peduncle/core/eval/PosePlan.h"
#include "peduncle/core/io/CloudIO.h"
#include "peduncle/core/pose/CloudCuts.h"
#include "peduncle/core/pose/CutEvaluation.h"

namespace peduncle::cli {

namespace {

struct CutposeOptions {
  std::string model, pepperModel, out, fruit = "auto", detections = "model";
  CloudSelection clouds;
  ClassOptions classes;
  std::optional<double> cutDistance;
  float threshold = core::kDefaultCutThreshold;
  bool json = false, truth = false;
  PlanFlags plan;  // one array task per cloud (core/eval/PosePlan.h)
};

std::string summaryText(const nlohmann::json& s) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(1) << 100.0 * s["success_rate"].get<double>() << " % cut ("
    << s["succeeded"] << " of " << s["counted"]
    << " peppers with a peduncle at least half visible; " << s["found"]
    << " found), median distance " << s["median_distance_mm"].get<double>()
    << " mm, median axis error " << s["median_axis_error_deg"].get<double>() << " deg; "
    << s["hidden"] << " hidden peduncles, " << s["hidden_guessed"] << " of them cut anyway";
  return o.str();
}

/// One cloud's poses for a person.
void printCloud(const nlohmann::json& cj) {
  std::cout << cj["file"].get<std::string>() << ": " << cj["peppers"].size() << " pepper(s), "
            << std::fixed << std::setprecision(2) << cj["seconds"].get<double>() << " s\n";
  for (const auto& p : cj["peppers"]) {
    std::cout << "  pepper " << p["id"] << ": " << p["status"].get<std::string>();
    if (p["status"] == "ok")
      std::cout << std::setprecision(4) << " cut at (" << p["cut_point"][0].get<double>() << ", "
                << p["cut_point"][1].get<double>() << ", " << p["cut_point"][2].get<double>()
                << ") axis (" << p["axis"][0].get<double>() << ", " << p["axis"][1].get<double>()
                << ", " << p["axis"][2].get<double>() << ") confidence " << std::setprecision(2)
                << p["confidence"].get<double>() << ", " << p["support"] << " detections";
    else
      std::cout << ": " << p["reason"].get<std::string>();
    std::cout << "\n";
  }
}

/// The report, local or collected: written to `out` when given, printed as JSON or text.
int finishCutpose(const nlohmann::ordered_json& report, const std::string& out, bool json) {
  if (!json && report.contains("evaluation"))
    std::cout << "cut success: " << summaryText(report["evaluation"]) << "\n";
  if (!out.empty()) {
    if (auto st = core::writeFileAtomically(out, report.dump(1) + "\n"); !st.ok())
      return failInput(st.error());
    if (!json)
      std::cout << "wrote " << out << "\n";
  }
  if (json)
    std::cout << report.dump() << "\n";
  return kExitOk;
}

/// cutpose --plan DIR --cell K, and --collect DIR.
int runCutposeTask(const CutposeOptions& o) {
  const PlanFlags& f = o.plan;
  if (f.cell >= 0) {
    CliProgress bar(true);
    auto r = core::runPosePlanCell(f.plan, static_cast<std::size_t>(f.cell), &bar.progress());
    if (!r.ok())
      return failInput(r.error());
    if (o.json)
      std::cout << r.value().dump() << "\n";
    else
      printCloud(r.value());
    return kExitOk;
  }
  CliProgress bar(o.json);
  if (const int code = waitForPlanJob(f, &bar.progress()); code != kExitOk)
    return code;
  core::PoseCollection c;
  auto r = core::collectPosePlan(f.collect, &c);
  if (!r.ok()) {
    if (c.status.tasks == 0 || c.status.complete())
      return failInput(r.error());
    return reportIncompletePlan(f, f.collect, c.status, r.error(), o.json);
  }
  if (f.resubmit)
    std::cerr << "peduncle cutpose: every cloud is done, nothing to resubmit\n";
  if (!o.json)
    std::cout << "collected " << c.plan.clouds.size() << " clouds into " << c.plan.out << "\n";
  return finishCutpose(r.value(), {}, o.json);
}

int runCutpose(const CutposeOptions& o) {
  if (const auto why = o.plan.misuse(); !why.empty()) {
    std::cerr << "peduncle cutpose: " << why << "\n";
    return kExitUsage;
  }
  if (o.plan.cell >= 0 || !o.plan.collect.empty())
    return runCutposeTask(o);
  if (o.model.empty()) {
    std::cerr << "peduncle cutpose: --model is required\n";
    return kExitUsage;
  }
  auto refs = o.clouds.resolve();
  if (!refs.ok())
    return CloudSelection::fail("cutpose", refs.error());
  CliProgress bar(o.json);
  auto model = core::Model::load(o.model);
  if (!model.ok())
    return failInput(model.error());
  // The stalk is the target class (--target, the dataset's, else peduncle), the fruit the
  // schema's fruit class (LabelSchema::fruitId: "role": "fruit", else pepper or fruit).
  int exitCode = kExitOk;
  const auto classes = o.classes.resolveOrReport("cutpose", o.clouds, exitCode);
  if (!classes)
    return exitCode;
  const auto fruit = classes->fruit();
  if (!fruit.ok()) {
    std::cerr << "peduncle cutpose: " << fruit.error().reason << "\n";
    return kExitUsage;
  }
  if (model.value().positiveLabel != classes->roles.target)
    return failInput(core::Error{o.model,
                                 "finds '" + model.value().className(model.value().positiveLabel) +
                                     "'; --model wants the detector of '" +
                                     classes->schema->nameOf(classes->roles.target) +
                                     "' (a pepper model, the fruit finder, goes in --pepper-model)",
                                 core::ErrorKind::Invalid});
  std::optional<core::Model> pepper;
  if (!o.pepperModel.empty()) {
    auto p = core::Model::load(o.pepperModel);
    if (!p.ok())
      return failInput(p.error());
    pepper = std::move(p).value();
  }
  if (o.fruit == "model" && !pepper) {
    std::cerr << "peduncle cutpose: --fruit model needs --pepper-model\n";
    return kExitUsage;
  }
  core::PoseSettings settings;
  settings.model = o.model;
  settings.pepperModel = o.pepperModel;
  settings.params.cutDistance = o.cutDistance ? *o.cutDistance : o.clouds.cutDistance();
  settings.params.threshold = o.threshold;
  settings.params.peduncleLabel = classes->roles.target;
  settings.params.fruitLabel = fruit.value();
  settings.schema = classes->schema;
  settings.fruit = o.fruit == "labels"  ? core::FruitSource::Labels
                   : o.fruit == "model" ? core::FruitSource::Model
                                        : core::FruitSource::Auto;
  settings.detections =
      o.detections == "labels" ? core::DetectionSource::Labels : core::DetectionSource::Model;
  settings.truth = o.truth;
  std::vector<core::PoseCloud> clouds;
  for (const auto& ref : refs.value())
    clouds.push_back({ref.id.empty() ? std::filesystem::path(ref.path).stem().string() : ref.id,
                      ref.path, ref.truth, ref.trip});

  if (!o.plan.plan.empty()) {
    if (classes->explicitRoles || !classes->names().empty()) {
      // A plan's cells run from plan.json, which records no classes yet.
      std::cerr << "peduncle cutpose: --plan runs the paper's classes only; --target and a "
                   "dataset's own classes need a local run\n";
      return kExitUsage;
    }
    core::PosePlan plan;
    plan.settings = settings;
    plan.clouds = clouds;
    plan.out = o.out;
    plan.dataset = o.clouds.dataset;
    plan.split = o.clouds.split;
    plan.subset = o.clouds.subset;
    plan.slurm = o.plan.slurm;
    if (auto st = core::writePosePlan(o.plan.plan, plan); !st.ok())
      return failInput(st.error());
    return reportPlanWritten(o.plan, clouds.size(), o.json);
  }
  const core::PoseModels models{std::move(model).value(), std::move(pepper)};
  std::vector<nlohmann::ordered_json> entries;
  for (std::size_t c = 0; c < clouds.size(); ++c) {
    core::SubProgress part(&bar.progress(), double(c) / clouds.size(),
                           double(c + 1) / clouds.size());
    auto entry = core::cloudPosesJson(models, clouds[c], settings, part.get());
    if (!entry.ok())
      return failInput(entry.error());
    if (!o.json)
      printCloud(entry.value());
    entries.push_back(std::move(entry).value());
  }
  return finishCutpose(core::posesReport(settings, clouds, entries), o.out, o.json);
}

}  // namespace

void addCutposeCommand(CLI::App& app, Runner& run) {
  auto opts = std::make_shared<CutposeOptions>();
  auto* sub = app.add_subcommand(
      "cutpose", "Per pepper, where to cut its peduncle: cut point, axis, approach, confidence");
  sub->add_option("--model", opts->model, "peduncle detector from `peduncle train`");
  sub->add_option("--pepper-model", opts->pepperModel,
                  "fruit finder from `peduncle train --target pepper` (else the cloud's painted "
                  "pepper labels)");
  sub->add_option("--fruit", opts->fruit,
                  "where the fruit comes from: auto (the pepper model if given, else the "
                  "labels), labels or model")
      ->check(CLI::IsMember({"auto", "labels", "model"}));
  sub->add_option("--detections", opts->detections,
                  "where the peduncle points come from: model (the detector's scores, default) "
                  "or labels (the cloud's painted peduncle: the pose of the ground truth)")
      ->check(CLI::IsMember({"model", "labels"}));
  opts->clouds.add(sub, "test");
  opts->classes.add(sub,
                    "the stalk: the detector's class and, with --detections labels, the "
                    "painted one; the fruit is the schema's fruit class",
                    false);
  sub->add_option("--cut-distance", opts->cutDistance,
                  "metres along the stalk from the fruit top (default: the manifest's, else "
                  "0.015)")
      ->check(CLI::Range(0.001, 0.2));
  sub->add_option("--threshold", opts->threshold,
                  "decision value above which a point is a peduncle detection (default " +
                      CLI::detail::to_string(core::kDefaultCutThreshold) + ")")
      ->check(finiteNumber());
  sub->add_flag("--truth", opts->truth,
                "compare with the truth files (NAME.truth.json beside each cloud, or the "
                "manifest's): distance to the centreline, axis error, success");
  sub->add_option("--out", opts->out,
                  "also write the JSON to this file (atomically); with --plan, where --collect "
                  "writes it (default DIR/cutpose.json)");
  sub->add_flag("--json", opts->json, "print one JSON object to stdout");
  opts->plan.add(sub, "cutpose", "cloud", "the JSON of --out (default DIR/cutpose.json)");
  sub->callback([&run, opts] { run = [opts] { return runCutpose(*opts); }; });
}

}  // namespace peduncle::cli
