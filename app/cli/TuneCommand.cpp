#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "CliProgress.h"
#include "CloudSelection.h"
#include "Commands.h"
#include "PipelineOptions.h"
#include "peduncle/core/detector/NamedConfig.h"
#include "peduncle/core/eval/Tune.h"
#include "peduncle/core/io/Dataset.h"
#include "peduncle/plot/Heatmap.h"

namespace peduncle::cli {

namespace {

struct TuneCliOptions {
  std::string out;
  CloudSelection clouds;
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
};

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
  CliProgress bar(o.json);
  auto r = core::runTune(t, &bar.progress());
  if (!r.ok()) {
    if (!r.error().file.empty())
      return failInput(r.error());
    return failInput(r.error().rephrased("", o.out + ": " + r.error().reason));
  }
  const auto& res = r.value();
  if (auto st = plot::renderTuneHeatmaps(o.out + "/heatmap.png", t.cells, res.rows, res.best);
      !st.ok())
    return failInput(st.error());
  nlohmann::ordered_json j;
  j["kernel"] = core::kernelName(res.best.kernel);
  j["gamma"] = res.best.gamma;
  j["C"] = res.best.C;
  j["degree"] = res.best.degree;
  j["mean_auc_pr"] = res.bestMeanAucPr;
  j["mean_average_precision"] = res.bestMeanAveragePrecision;
  j["cells"] = t.cells.size();
  j["rows"] = res.rows.size();
  j["resumed_rows"] = res.resumed;
  j["folds"] = core::tuneFolds(t);
  j["best_model"] = res.bestModelPath;
  if (o.json) {
    std::cout << j.dump() << "\n";
  } else {
    std::cout << "best: " << j["kernel"].get<std::string>() << " gamma " << res.best.gamma << " C "
              << res.best.C << ": mean validation AUC " << res.bestMeanAucPr << ", AP "
              << res.bestMeanAveragePrecision << " (" << res.rows.size() << " fits, " << res.resumed
              << " resumed)\nwrote " << o.out << "/tune.csv, heatmap.png, best.model\n";
  }
  return kExitOk;
}

}  // namespace

void addTuneCommand(CLI::App& app, Runner& run) {
  auto opts = std::make_shared<TuneCliOptions>();
  auto* sub = app.add_subcommand("tune",
                                 "Grid search over kernels x gamma x C with cross-validation "
                                 "grouped by cloud; writes tune.csv, heatmap.png, best.model");
  sub->add_option("--out", opts->out, "output folder (rerun into it to resume)")->required();
  opts->clouds.add(sub, "train");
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
  sub->add_option("--folds", opts->folds, "folds grouped by cloud (default 3)");
  sub->add_option("--max-samples", opts->maxSamples, "cap fitting points per fit (stratified)");
  sub->add_option("--seed", opts->seed, "seed of folds and samples (default 1)");
  sub->add_option("--threads", opts->threads, "grid cells in parallel (default: all cores)");
  opts->feat.add(sub);
  opts->pre.add(sub);
  sub->add_flag("--standardise", opts->standardise, "standardise each feature");
  sub->add_flag("--balance", opts->balance, "class weights n/(2 n_class)");
  sub->add_flag("--json", opts->json, "print the best setting as one JSON object");
  sub->callback([&run, opts] { run = [opts] { return runTuneCommand(*opts); }; });
}

}  // namespace peduncle::cli
