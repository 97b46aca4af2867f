#include <chrono>
#include <iostream>
#include <nlohmann/json.hpp>

#include "ClassOptions.h"
#include "CliProgress.h"
#include "CloudSelection.h"
#include "Commands.h"
#include "PipelineOptions.h"
#include "peduncle/core/cloud/LabelSchema.h"
#include "peduncle/core/detector/Detector.h"
#include "peduncle/core/detector/NamedConfig.h"
#include "peduncle/core/features/PreparedCloud.h"

namespace peduncle::cli {

namespace {

struct TrainCliOptions {
  std::string out;
  CloudSelection clouds;
  std::string config = "paper";
  ClassOptions classes;
  PreprocessFlags pre;
  FeatureFlags feat;
  std::optional<std::string> kernel;
  std::optional<double> gamma, C, coef0;
  std::optional<int> degree;
  std::size_t maxSamples = 0;
  uint32_t seed = 1;
  bool standardise = false, noStandardise = false;
  bool balance = false, probability = false, json = false;
};

int runTrain(const TrainCliOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  // The named configuration first; explicit flags override it.
  auto named = core::namedConfig(o.config);
  if (!named.ok()) {
    std::cerr << "peduncle train: " << named.error().reason << "\n";
    return kExitUsage;
  }
  core::DetectorConfig config = named.value();
  core::PreprocessConfig& pre = config.preprocess;
  core::FeatureConfig& feat = config.features;
  core::TrainOptions& train = config.train;
  for (const std::string& why : {o.pre.apply(pre), o.feat.apply(feat)})
    if (!why.empty()) {
      std::cerr << "peduncle train: " << why << "\n";
      return kExitUsage;
    }
  if (o.kernel) {
    auto k = core::kernelFromName(*o.kernel);
    if (!k.ok()) {
      std::cerr << "peduncle train: --kernel: " << k.error().reason << "\n";
      return kExitUsage;
    }
    train.svm.kernel = k.value();
  }
  int exitCode = kExitOk;
  const auto setup = o.classes.resolveOrReport("train", o.clouds, exitCode);
  if (!setup)
    return exitCode;
  train.positiveLabel = setup->roles.target;
  train.negativeLabels = setup->roles.negatives;
  train.ignoredLabels = setup->roles.ignored;
  train.labelNames = setup->names();
  if (o.gamma && !(*o.gamma >= 0)) {
    std::cerr << "peduncle train: --gamma: expected a number >= 0, got " << *o.gamma << "\n";
    return kExitUsage;
  }
  if (o.C && !(*o.C > 0)) {
    std::cerr << "peduncle train: --C: expected a number > 0, got " << *o.C << "\n";
    return kExitUsage;
  }
  if (o.gamma)
    train.svm.gamma = *o.gamma;
  if (o.C)
    train.svm.C = *o.C;
  if (o.degree)
    train.svm.degree = *o.degree;
  if (o.coef0)
    train.svm.coef0 = *o.coef0;
  train.svm.balance = o.balance;
  train.svm.probability = o.probability;
  if (o.standardise)
    train.standardise = true;
  if (o.noStandardise)
    train.standardise = false;
  train.maxSamples = o.maxSamples;
  train.seed = o.seed;

  auto selected = o.clouds.resolve();
  if (!selected.ok())
    return CloudSelection::fail("train", selected.error());
  const auto& clouds = selected.value();
  CliProgress bar(o.json);
  std::vector<core::PreparedCloud> prepared;
  for (std::size_t c = 0; c < clouds.size(); ++c) {
    core::SubProgress sub(&bar.progress(), 0.5 * double(c) / double(clouds.size()),
                          0.5 * double(c + 1) / double(clouds.size()));
    auto p = core::prepareCloud(clouds[c].path, pre, feat, sub.get(), setup->read());
    if (!p.ok())
      return failInput(p.error());
    p.value().name = clouds[c].id;
    prepared.push_back(std::move(p).value());
  }
  std::vector<const core::PreparedCloud*> inputs;
  for (const auto& p : prepared)
    inputs.push_back(&p);
  core::SubProgress fit(&bar.progress(), 0.5, 0.98);
  auto model = core::trainDetector(inputs, config, fit.get());
  if (!model.ok()) {
    std::string names;
    for (const auto& c : clouds)
      names += (names.empty() ? "" : ", ") + c.path;
    return failInput(model.error().rephrased("", names + ": " + model.error().reason));
  }
  auto& m = model.value();
  if (auto st = m.save(o.out); !st.ok())
    return failInput(st.error());
  const double total =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  nlohmann::ordered_json j;
  j["model"] = o.out;
  j["support_vectors"] = m.supportVectors();
  j["train_points"] = m.training.points;
  j["target"] = m.className(m.positiveLabel);
  if (!m.roles().ignored.empty()) {
    j["ignore"] = nlohmann::ordered_json::array();
    for (uint32_t id : m.roles().ignored)
      j["ignore"].push_back(m.className(id));
  }
  j["train_positives"] = m.training.positives;
  j["available_points"] = m.training.available;
  j["seconds"] = m.training.seconds;
  j["total_seconds"] = total;
  j["kernel"] = core::kernelName(m.params.kernel);
  j["gamma"] = m.params.gamma;
  j["C"] = m.params.C;
  j["features"] = feat.toList();
  j["train_auc_pr"] = m.training.trainAucPr;
  j["train_average_precision"] = m.training.trainAveragePrecision;
  if (o.json) {
    std::cout << j.dump() << "\n";
  } else {
    std::cout << "trained " << j["kernel"].get<std::string>() << " SVM (gamma " << m.params.gamma
              << ", C " << m.params.C << ") on " << m.training.points << " points ("
              << m.training.positives << " " << j["target"].get<std::string>() << ") from "
              << clouds.size() << " cloud(s) in " << m.training.seconds
              << " s: " << m.supportVectors() << " support vectors; "
              << "training-set AUC " << m.training.trainAucPr << ", AP "
              << m.training.trainAveragePrecision << "\nwrote " << o.out << "\n";
  }
  return kExitOk;
}

}  // namespace

void addTrainCommand(CLI::App& app, Runner& run) {
  auto opts = std::make_shared<TrainCliOptions>();
  auto* sub = app.add_subcommand("train", "Train the peduncle detector (C-SVC) on labelled clouds");
  sub->add_option("--out", opts->out, "model file to write")->required();
  opts->clouds.add(sub, "train");
  sub->add_option(
         "--config", opts->config,
         "paper: HSV+FPFH-33, RBF gamma 0.01, C 100 (default); best: hue2+fpfh-ms+context, "
         "standardised, RBF gamma 0.002, C 10")
      ->check(CLI::IsMember({"paper", "best"}));
  opts->feat.add(sub);
  opts->pre.add(sub);
  opts->classes.add(sub,
                    "peduncle: the detector; pepper: the fruit finder cutpose --pepper-model "
                    "uses; any class of a dataset's own schema");
  sub->add_option("--kernel", opts->kernel, "rbf, linear, poly or sigmoid (default rbf)");
  sub->add_option("--gamma", opts->gamma, "kernel gamma (default 0.01)");
  sub->add_option("--C", opts->C, "soft-margin C (default 100)");
  sub->add_option("--degree", opts->degree, "poly degree (default 3)");
  sub->add_option("--coef0", opts->coef0, "poly/sigmoid coef0 (default 0)");
  sub->add_option("--max-samples", opts->maxSamples,
                  "train on at most N points, a stratified sample (0 = all)");
  sub->add_option("--seed", opts->seed, "seed of the --max-samples sample (default 1)");
  sub->add_flag("--balance", opts->balance, "weight classes by n/(2 n_class)");
  sub->add_flag("--probability", opts->probability, "also fit Platt probabilities");
  sub->add_flag("--standardise", opts->standardise,
                "standardise each feature (stored in the model)");
  sub->add_flag("--no-standardise", opts->noStandardise, "do not standardise (overrides --config)")
      ->excludes("--standardise");
  sub->add_flag("--json", opts->json, "print one JSON object to stdout");
  sub->callback([&run, opts] { run = [opts] { return runTrain(*opts); }; });
}

}  // namespace peduncle::cli
