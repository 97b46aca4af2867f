#include <chrono>
#include <iostream>
#include <nlohmann/json.hpp>

#include <filesystem>

#include "CliProgress.h"
#include "CloudSelection.h"
#include "Commands.h"
#include "PipelineOptions.h"
#include "PlanCli.h"
#include "peduncle/core/detector/BatchPredictor.h"
#include "peduncle/core/eval/SweepPlan.h"
#include "peduncle/core/features/PreparedCloud.h"
#include "peduncle/core/io/Dataset.h"

namespace peduncle::cli {

namespace {

struct PredictOptions {
  std::string model, in, out;
  double threshold = 0.0;
  PreprocessFlags pre;
  bool json = false;
  // Batch scoring over many clouds, as a plan for a cluster (core/eval/SweepPlan.h).
  CloudSelection clouds;
  PlanFlags cluster;
};

nlohmann::ordered_json collectionJson(const core::ScoreCollection& c) {
  nlohmann::ordered_json j;
  j["clouds"] = c.status.tasks;
  j["done"] = c.status.done.size();
  j["missing"] = c.status.missing;
  j["failed"] = c.status.failed;
  j["labelled"] = c.labelled;
  j["positives"] = c.positives;
  j["auc_pr"] = c.aucPr;
  j["average_precision"] = c.averagePrecision;
  j["out"] = c.plan.outDir;
  return j;
}

int collectScores(const PredictOptions& o, const std::string& dir) {
  CliProgress bar(o.json);
  if (const int code = waitForPlanJob(o.cluster, &bar.progress()); code != kExitOk)
    return code;
  core::ScoreCollection c;
  auto r = core::collectScorePlan(dir, &c);
  if (!r.ok()) {
    if (c.status.tasks == 0 || c.status.complete())
      return failInput(r.error());
    return reportIncompletePlan(o.cluster, dir, c.status, r.error(), o.json, collectionJson(c));
  }
  if (o.json)
    std::cout << collectionJson(c).dump() << "\n";
  else
    std::cout << "scored " << c.clouds.size() << " clouds: AUC-PR " << c.aucPr << ", AP "
              << c.averagePrecision << " over " << c.labelled << " labelled points\nwrote "
              << c.plan.outDir << "/summary.json, summary.csv and the scored clouds\n";
  return kExitOk;
}

/// predict --dataset/CLOUD...: a plan (--plan DIR), one cloud of it (--cell K), or all of
/// them here, one after the other (the same files as on a cluster).
int runBatch(const PredictOptions& o) {
  if (o.cluster.cell >= 0) {
    CliProgress bar(true);
    auto r = core::runScorePlanCell(o.cluster.plan, static_cast<std::size_t>(o.cluster.cell),
                                    &bar.progress());
    if (!r.ok())
      return failInput(r.error());
    if (o.json)
      std::cout << nlohmann::ordered_json{{"cell", o.cluster.cell},
                                          {"id", r.value().id},
                                          {"scored", r.value().scored},
                                          {"auc_pr", r.value().aucPr}}
                       .dump()
                << "\n";
    else
      std::cout << "cloud " << o.cluster.cell << " (" << r.value().id << "): wrote "
                << r.value().scored << "\n";
    return kExitOk;
  }
  if (o.model.empty()) {
    std::cerr << "peduncle predict: --model is required\n";
    return kExitUsage;
  }
  core::ScorePlan plan;
  plan.model = o.model;
  plan.threshold = o.threshold;
  plan.slurm = o.cluster.slurm;
  plan.outDir = o.out;
  if (!o.clouds.dataset.empty() && o.clouds.split.empty()) {
    if (!o.clouds.subset.empty()) {
      std::cerr << "peduncle predict: --subset needs --split\n";
      return kExitUsage;
    }
    auto d = core::loadManifest(o.clouds.dataset);
    if (!d.ok())
      return failInput(d.error());
    for (const auto& c : d.value().clouds)
      plan.clouds.push_back({c.id, c.resolvedPath});
  } else {
    auto selected = o.clouds.resolve();
    if (!selected.ok())
      return CloudSelection::fail("predict", selected.error());
    for (const auto& c : selected.value())
      plan.clouds.push_back(
          {o.clouds.dataset.empty() ? std::filesystem::path(c.path).stem().string() : c.id,
           c.path});
  }
  plan.dataset = o.clouds.dataset;
  plan.split = o.clouds.split;
  plan.subset = o.clouds.split.empty() ? "" : (o.clouds.subset.empty() ? "test" : o.clouds.subset);
  const std::string dir = o.cluster.plan.empty() ? o.out + "/plan" : o.cluster.plan;
  if (o.cluster.plan.empty() && o.out.empty()) {
    std::cerr << "peduncle predict: --out DIR is required (or --plan DIR)\n";
    return kExitUsage;
  }
  if (auto st = core::writeScorePlan(dir, plan); !st.ok())
    return failInput(st.error());
  if (!o.cluster.plan.empty())
    return reportPlanWritten(o.cluster, plan.clouds.size(), o.json,
                             {{"clouds", plan.clouds.size()}});
  // Here, cloud after cloud.
  CliProgress bar(o.json);
  for (std::size_t k = 0; k < plan.clouds.size(); ++k) {
    core::SubProgress part(&bar.progress(), double(k) / double(plan.clouds.size()),
                           double(k + 1) / double(plan.clouds.size()), plan.clouds[k].id + ": ");
    auto r = core::runScorePlanCell(dir, k, part.get());
    if (!r.ok())
      return failInput(r.error());
  }
  return collectScores(o, dir);
}

int runPredict(const PredictOptions& o) {
  const bool batch = !o.cluster.plan.empty() || !o.cluster.collect.empty() || o.cluster.cell >= 0 ||
                     !o.clouds.dataset.empty() || !o.clouds.clouds.empty();
  if (!batch && (o.cluster.resubmit || o.cluster.submit || !o.cluster.wait.empty())) {
    std::cerr << "peduncle predict: --resubmit, --submit and --wait go with --plan or --collect\n";
    return kExitUsage;
  }
  if (!o.cluster.collect.empty()) {
    if (!o.cluster.plan.empty() || o.cluster.cell >= 0) {
      std::cerr << "peduncle predict: --collect goes alone (not with --plan or --cell)\n";
      return kExitUsage;
    }
    return collectScores(o, o.cluster.collect);
  }
  if (o.cluster.cell >= 0 && o.cluster.plan.empty()) {
    std::cerr << "peduncle predict: --cell needs --plan DIR\n";
    return kExitUsage;
  }
  if (batch) {
    if (!o.in.empty()) {
      std::cerr << "peduncle predict: --in scores one cloud; give --dataset or clouds instead\n";
      return kExitUsage;
    }
    return runBatch(o);
  }
  if (o.model.empty() || o.in.empty() || o.out.empty()) {
    std::cerr << "peduncle predict: --model, --in and --out are required\n";
    return kExitUsage;
  }
  CliProgress bar(o.json);
  auto model = core::Model::load(o.model);
  if (!model.ok())
    return failInput(model.error());
  const auto& m = model.value();
  core::PreprocessConfig pre = m.preprocess;  // what the model was trained with
  if (auto why = o.pre.apply(pre); !why.empty()) {
    std::cerr << "peduncle predict: " << why << "\n";
    return kExitUsage;
  }
  const auto t0 = std::chrono::steady_clock::now();
  core::SubProgress prep(&bar.progress(), 0.0, 0.6);
  auto prepared = core::prepareCloud(o.in, pre, m.features, prep.get());
  if (!prepared.ok())
    return failInput(prepared.error());
  auto& p = prepared.value();
  warnAboutUnits(o.in, p.cloud, std::max(m.features.normalRadius, m.features.featureRadius));
  core::SubProgress scoring(&bar.progress(), 0.6, 0.95);
  core::BatchPredictor predictor(m);
  const auto t1 = std::chrono::steady_clock::now();
  const auto scores = predictor.decision(p.features, scoring.get());
  const auto t2 = std::chrono::steady_clock::now();
  std::vector<uint32_t> predicted(scores.size());
  std::size_t positives = 0;
  for (std::size_t i = 0; i < scores.size(); ++i) {
    predicted[i] = scores[i] >= o.threshold ? 2u : 0u;
    positives += predicted[i] == 2u;
  }
  p.cloud.setScores(scores);
  core::WriteOptions w;
  w.extraFields = {{"predicted", &predicted}};
  if (auto st = core::writeCloud(o.out, p.cloud, w); !st.ok())
    return failInput(st.error());
  nlohmann::ordered_json j;
  j["points"] = p.cloud.size();
  j["input_points"] = p.sourcePoints;
  j["predicted_peduncle"] = positives;
  j["threshold"] = o.threshold;
  j["predictor"] = predictor.path();
  j["support_vectors"] = m.supportVectors();
  j["seconds_prepare"] = std::chrono::duration<double>(t1 - t0).count();
  j["seconds_scoring"] = std::chrono::duration<double>(t2 - t1).count();
  j["out"] = o.out;
  if (o.json)
    std::cout << j.dump() << "\n";
  else
    std::cout << "scored " << p.cloud.size() << " points (" << p.sourcePoints
              << " before preprocessing): " << positives << " predicted peduncle at threshold "
              << o.threshold << "\nwrote " << o.out << " (fields: label = input label, score, "
              << "predicted = 2 peduncle / 0 not)\n";
  return kExitOk;
}

}  // namespace

void addPredictCommand(CLI::App& app, Runner& run) {
  auto opts = std::make_shared<PredictOptions>();
  auto* sub = app.add_subcommand(
      "predict", "Score every point (after the model's preprocessing) and write the scored cloud");
  sub->add_option("--model", opts->model, "model file from `peduncle train`");
  sub->add_option("--in", opts->in, "cloud to score");
  sub->add_option("--out", opts->out,
                  "scored cloud (.ply, .pcd or .xyz); with --dataset or CLOUD..., the folder of "
                  "the scored clouds and summary.json");
  sub->add_option("--threshold", opts->threshold,
                  "decision value at or above which a point is "
                  "peduncle (default 0)")
      ->check(finiteNumber());
  opts->pre.add(sub);
  sub->add_flag("--json", opts->json, "print one JSON object to stdout");
  opts->clouds.add(sub, "test");
  opts->cluster.add(sub, "predict", "cloud", "summary.json and summary.csv");
  sub->callback([&run, opts] { run = [opts] { return runPredict(*opts); }; });
}

}  // namespace peduncle::cli
