// peduncle reproduce: the paper's experiments on a dataset with the paper's splits, as a
// report (report.md + PNG figures) with the paper's numbers beside ours.

#include <omp.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "CliProgress.h"
#include "Commands.h"
#include "peduncle/core/base/AtomicFile.h"
#include "peduncle/core/detector/BatchPredictor.h"
#include "peduncle/core/detector/Detector.h"
#include "peduncle/core/detector/NamedConfig.h"
#include "peduncle/core/eval/Evaluate.h"
#include "peduncle/core/eval/Tune.h"
#include "peduncle/core/features/FeatureCache.h"
#include "peduncle/core/io/Dataset.h"
#include "peduncle/ui/PlotRenderer.h"

namespace peduncle::cli {

namespace {

struct ReproduceOptions {
  std::string dataset, report;
  std::size_t maxSamples = 6000, selectionSamples = 2000;
  std::vector<double> selectionGammas, selectionCs;
  bool json = false;
};

using Clouds = std::vector<const core::DatasetCloud*>;

/// Everything the sections share: the dataset, the cache folder and the progress.
struct Context {
  const core::Dataset& d;
  std::string cache;
  core::Progress* progress;
};

std::string fmt(double v, int digits = 3) {
  char b[32];
  std::snprintf(b, sizeof(b), "%.*f", digits, v);
  return b;
}

core::Result<core::CloudFeatures> featuresOf(const Context& ctx, const core::DatasetCloud& c,
                                             const core::DetectorConfig& cfg) {
  return core::cachedFeatures(c.resolvedPath, cfg.features, cfg.preprocess, ctx.cache);
}

core::Result<core::Model> trainOn(const Context& ctx, const Clouds& clouds,
                                  const core::DetectorConfig& cfg, std::size_t maxSamples) {
  core::TrainingSet set;
  set.dimension = cfg.features.dimension();
  for (const auto* c : clouds) {
    auto f = featuresOf(ctx, *c, cfg);
    if (!f.ok())
      return f.error();
    set.append(f.value().features, f.value().labels, c->id);
  }
  core::TrainOptions t = cfg.train;
  t.maxSamples = maxSamples;
  return core::trainModel(set, cfg.features, cfg.preprocess, t);
}

/// Scores of the labelled points of `clouds`, grouped: all, trip1, trip2, red, green, mixed.
core::Result<std::map<std::string, core::EvaluationSummary>> evaluateGroups(
    const Context& ctx, const core::Model& model, const Clouds& clouds,
    const core::DetectorConfig& cfg) {
  core::BatchPredictor predictor(model);
  std::map<std::string, core::LabelledScores> scores;
  for (const auto* c : clouds) {
    auto f = featuresOf(ctx, *c, cfg);
    if (!f.ok())
      return f.error();
    const auto s = predictor.decision(f.value().features);
    for (const std::string& g :
         {std::string("all"), core::evaluationGroup("trip", c->id, c->colour, c->trip), c->colour})
      scores[g].append(s, f.value().labels);
  }
  std::map<std::string, core::EvaluationSummary> out;
  for (const auto& [g, s] : scores) {
    auto sum = core::summarise(s);
    if (sum.ok())
      out[g] = std::move(sum).value();
  }
  return out;
}

Clouds filter(const Clouds& in, const std::function<bool(const core::DatasetCloud&)>& keep) {
  Clouds out;
  for (const auto* c : in)
    if (keep(*c))
      out.push_back(c);
  return out;
}

int runReproduce(const ReproduceOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  auto loaded = core::loadManifest(o.dataset);
  if (!loaded.ok())
    return failInput(loaded.error().message());
  const auto& d = loaded.value();
  for (const char* split : {"50-50", "79-21"})
    if (!d.splits.count(split))
      return failInput(o.dataset + ": the manifest has no '" + std::string(split) +
                       "' split (generate it with `peduncle generate --preset paper`)");
  std::error_code ec;
  std::filesystem::create_directories(o.report + "/cache", ec);
  if (ec)
    return failInput(o.report + ": cannot create the report folder: " + ec.message());
  CliProgress bar(o.json);
  Context ctx{d, o.report + "/cache", &bar.progress()};
  // libsvm prints "WARNING: reaching max number of iterations" straight to stderr for slow
  // linear fits; the fits still finish and are reported.
  const auto paper = core::namedConfig("paper").value();
  const auto best = core::namedConfig("best").value();
  nlohmann::ordered_json j;
  std::ostringstream md;
  md << "# Peduncle Studio: the paper's experiments reproduced\n\n"
     << "Dataset: `" << std::filesystem::path(o.dataset).filename().string() << "` ("
     << d.clouds.size() << " clouds, \"" << d.name
     << "\"). AUC = trapezoidal area under the precision-recall curve; "
     << "AP = average precision. Fixed seeds: the numbers are the same on every run (timings "
        "aside). "
     << "Training is capped at a stratified sample of " << o.maxSamples
     << " labelled points per model (" << o.selectionSamples
     << " per fit in the model-selection sweep) to stay within minutes on 2 cores.\n\n";
  auto train5050 = d.subset("50-50", "train").value(), test5050 = d.subset("50-50", "test").value();
  auto isRed = [](const core::DatasetCloud& c) { return c.colour == "red"; };

  // 1. Model selection on red peppers only.
  bar.progress().report(0.02, "Model selection (red peppers)");
  const Clouds redTrain = filter(train5050, isRed);
  const Clouds redTest = filter(test5050, isRed);
  if (redTrain.size() < 2 || redTest.empty())
    return failInput(
        o.dataset +
        ": the 50-50 split needs at least 2 red training clouds and 1 red "
        "test cloud (model selection and the feature study use red peppers only); it has " +
        std::to_string(redTrain.size()) + " and " + std::to_string(redTest.size()));
  core::TuneOptions tune;
  tune.cells = o.selectionGammas.empty() && o.selectionCs.empty()
                   ? core::paperGrid({core::Kernel::Linear, core::Kernel::Rbf, core::Kernel::Poly})
                   : core::customGrid({core::Kernel::Linear, core::Kernel::Rbf, core::Kernel::Poly},
                                      o.selectionGammas, o.selectionCs, {});
  tune.folds = 3;
  for (const auto* c : redTrain)
    tune.train.push_back({c->id, c->resolvedPath});
  tune.features = paper.features;
  tune.preprocess = paper.preprocess;
  tune.maxSamples = o.selectionSamples;
  tune.outDir = o.report + "/model_selection";
  core::SubProgress tuneProgress(&bar.progress(), 0.02, 0.4);
  auto tuned = core::runTune(tune, tuneProgress.get());
  if (!tuned.ok())
    return failInput(o.report + ": model selection: " + tuned.error().reason);
  const auto means = core::meanAucPerCell(tune.cells, tuned.value().rows);
  md << "## 1. Model selection on red peppers\n\n"
     << redTrain.size()
     << " red clouds of the 50-50 training set, 3 folds grouped by cloud, the paper's features "
        "(HSV + FPFH-33, unscaled); 16 settings per kernel. Full table: "
        "`model_selection/tune.csv`.\n\n"
     << "| kernel | best setting | mean validation AUC | paper |\n|---|---|---|---|\n";
  j["model_selection"] = nlohmann::ordered_json::object();
  for (core::Kernel k : {core::Kernel::Linear, core::Kernel::Rbf, core::Kernel::Poly}) {
    std::size_t bestCell = tune.cells.size();
    for (std::size_t c = 0; c < tune.cells.size(); ++c)
      if (tune.cells[c].kernel == k &&
          (bestCell == tune.cells.size() || means[c] > means[bestCell]))
        bestCell = c;
    const auto& cell = tune.cells[bestCell];
    md << "| " << core::kernelName(k) << " | gamma " << cell.gamma << ", C " << cell.C << " | "
       << fmt(means[bestCell]) << " | "
       << (k == core::Kernel::Rbf ? "0.971 (gamma 0.01, C 100)" : "") << " |\n";
    j["model_selection"][core::kernelName(k)] = {
        {"gamma", cell.gamma}, {"C", cell.C}, {"mean_auc_pr", means[bestCell]}};
  }
  std::size_t paperCell = 0;
  for (std::size_t c = 0; c < tune.cells.size(); ++c)
    if (tune.cells[c].kernel == core::Kernel::Rbf && tune.cells[c].gamma == 0.01 &&
        tune.cells[c].C == 100)
      paperCell = c;
  j["model_selection"]["paper_setting_mean_auc_pr"] = means[paperCell];
  if (auto st = ui::renderTuneHeatmaps(o.report + "/model_selection/heatmap.png", tune.cells,
                                       tuned.value().rows, tuned.value().best);
      !st.ok())
    return failInput(st.error().message());
  md << "\nThe paper's choice (RBF, gamma 0.01, C 100) scores " << fmt(means[paperCell])
     << " here.\n\n![model selection](model_selection/heatmap.png)\n\n";

  // 2. Features on red peppers: HSV vs HSV+FPFH x linear vs RBF.
  bar.progress().report(0.42, "Features on red peppers");
  std::vector<std::pair<std::string, core::PrCurve>> featureCurves;
  md << "## 2. Features on red peppers\n\nTrained on the red clouds of the 50-50 training set, "
        "tested on its red test clouds. RBF: gamma 0.01, C 100; linear: C 100.\n\n"
     << "| features | kernel | AUC | AP |\n|---|---|---|---|\n";
  j["features_red"] = nlohmann::ordered_json::array();
  for (const char* list : {"hsv", "hsv,fpfh"})
    for (core::Kernel k : {core::Kernel::Linear, core::Kernel::Rbf}) {
      core::DetectorConfig cfg = paper;
      cfg.features = core::FeatureConfig::fromList(list).value();
      cfg.train.svm.kernel = k;
      auto m = trainOn(ctx, redTrain, cfg, o.maxSamples);
      if (!m.ok())
        return failInput(o.report + ": " + m.error().reason);
      auto g = evaluateGroups(ctx, m.value(), redTest, cfg);
      if (!g.ok())
        return failInput(g.error().message());
      auto all = g.value().find("all");
      if (all == g.value().end())
        return failInput(o.dataset +
                         ": the red test clouds of the 50-50 split have no labelled points");
      const auto& s = all->second;
      const std::string name = std::string(list) + " " + core::kernelName(k);
      featureCurves.emplace_back(name, s.curve);
      md << "| " << list << " | " << core::kernelName(k) << " | " << fmt(s.curve.aucPr) << " | "
         << fmt(s.curve.averagePrecision) << " |\n";
      j["features_red"].push_back({{"features", list},
                                   {"kernel", core::kernelName(k)},
                                   {"auc_pr", s.curve.aucPr},
                                   {"average_precision", s.curve.averagePrecision}});
    }
  {
    std::vector<ui::PrSeries> series;
    for (const auto& [n, c] : featureCurves)
      series.push_back({n, &c});
    if (auto st = ui::renderPrChart(o.report + "/fig_features_red.png",
                                    "Red peppers: features and kernels", series);
        !st.ok())
      return failInput(st.error().message());
  }
  md << "\n![features](fig_features_red.png)\n\nThe paper: RBF above linear, colour dominant for "
        "red "
        "peppers, PFH adding a little.\n\n";

  // 3 and 4. The splits per field trip, and per colour with the 50-50 model; 6. the ablation.
  struct Row {
    std::string config, split, group;
    double auc, ap;
  };
  std::vector<Row> ablation;
  std::map<std::string, std::map<std::string, core::EvaluationSummary>> paperResults;
  std::vector<std::pair<std::string, core::DetectorConfig>> configs = {{"paper", paper}};
  for (const auto& [name, list] :
       std::vector<std::pair<std::string, std::string>>{{"paper+hue2", "hue2,fpfh"},
                                                        {"paper+fpfh-ms", "hsv,fpfh-ms"},
                                                        {"paper+context", "hsv,fpfh,context"}}) {
    core::DetectorConfig cfg = paper;
    cfg.features = core::FeatureConfig::fromList(list).value();
    configs.emplace_back(name, cfg);
  }
  configs.emplace_back("best", best);
  double trainSeconds5050 = 0;
  std::optional<core::Model> paperSplitModel;  // reused for the speed section
  std::size_t step = 0;
  for (const auto& [name, cfg] : configs)
    for (const char* split : {"50-50", "79-21"}) {
      bar.progress().report(0.5 + 0.4 * double(step++) / double(configs.size() * 2),
                            "Ablation " + name + " " + split);
      auto train = d.subset(split, "train").value(), test = d.subset(split, "test").value();
      auto m = trainOn(ctx, train, cfg, o.maxSamples);
      if (!m.ok())
        return failInput(o.report + ": " + name + " " + split + ": " + m.error().reason);
      if (name == "paper" && std::string(split) == "50-50")
        trainSeconds5050 = m.value().training.seconds;
      auto g = evaluateGroups(ctx, m.value(), test, cfg);
      if (!g.ok())
        return failInput(g.error().message());
      for (const auto& [group, s] : g.value())
        ablation.push_back({name, split, group, s.curve.aucPr, s.curve.averagePrecision});
      if (name == "paper")
        paperResults[split] = g.value();
      if (name == "paper" && std::string(split) == "50-50")
        paperSplitModel = std::move(m).value();
    }
  const std::map<std::string, std::string> paperNumbers = {
      {"all", "0.71"},   {"trip1", "0.73"}, {"trip2", "0.54-0.67"},
      {"green", "0.52"}, {"red", "high"},   {"mixed", "between"}};
  md << "## 3. The 50-50 and 79-21 splits, per field trip (paper config)\n\n";
  for (const char* split : {"50-50", "79-21"}) {
    md << "| split | group | AUC | AP | points | peduncle | paper "
          "|\n|---|---|---|---|---|---|---|\n";
    std::vector<std::pair<std::string, core::PrCurve>> curves;
    for (const char* group : {"all", "trip1", "trip2"}) {
      auto it = paperResults[split].find(group);
      if (it == paperResults[split].end())
        continue;
      const auto& s = it->second;
      md << "| " << split << " | " << group << " | " << fmt(s.curve.aucPr) << " | "
         << fmt(s.curve.averagePrecision) << " | " << s.points << " | " << s.positives << " | "
         << paperNumbers.at(group) << " |\n";
      curves.emplace_back(group, s.curve);
    }
    std::vector<ui::PrSeries> series;
    for (const auto& [n, c] : curves)
      series.push_back({n, &c});
    const std::string fig = std::string("fig_split_") + split + ".png";
    if (auto st = ui::renderPrChart(o.report + "/" + fig,
                                    std::string("Split ") + split + ", paper config", series);
        !st.ok())
      return failInput(st.error().message());
    md << "\n![" << split << "](" << fig << ")\n\n";
  }
  md << "## 4. Per colour with the 50-50 model (paper config)\n\n| colour | AUC | AP | points | "
        "peduncle | paper |\n|---|---|---|---|---|---|\n";
  {
    std::vector<std::pair<std::string, core::PrCurve>> curves;
    for (const char* group : {"red", "green", "mixed"}) {
      auto it = paperResults["50-50"].find(group);
      if (it == paperResults["50-50"].end())
        continue;
      const auto& s = it->second;
      md << "| " << group << " | " << fmt(s.curve.aucPr) << " | " << fmt(s.curve.averagePrecision)
         << " | " << s.points << " | " << s.positives << " | " << paperNumbers.at(group) << " |\n";
      curves.emplace_back(group, s.curve);
    }
    std::vector<ui::PrSeries> series;
    for (const auto& [n, c] : curves)
      series.push_back({n, &c});
    if (auto st = ui::renderPrChart(o.report + "/fig_colour.png", "Per colour, 50-50, paper config",
                                    series);
        !st.ok())
      return failInput(st.error().message());
    md << "\n![colour](fig_colour.png)\n\n";
  }

  // 5. Speed.
  bar.progress().report(0.92, "Speed");
  const core::Model& speedModel = *paperSplitModel;
  core::FeatureMatrix rows;
  {
    std::vector<float> values;
    for (const auto* c : test5050) {
      auto f = featuresOf(ctx, *c, paper).value();
      values.insert(values.end(), f.features.values.data(),
                    f.features.values.data() + f.features.values.size());
      if (values.size() >= 6094u * 36u)
        break;
    }
    values.resize(std::min<std::size_t>(values.size(), 6094u * 36u));
    rows.values =
        Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
            values.data(), static_cast<Eigen::Index>(values.size() / 36), 36);
  }
  auto timeIt = [&](int threads) {
    core::BatchPredictor p(speedModel);
    p.setThreads(threads);
    const auto t0 = std::chrono::steady_clock::now();
    auto s = p.decision(rows);
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  const double one = timeIt(1), all = timeIt(0);
  md << "## 5. Speed\n\nPredicting " << rows.rows() << " points with the 50-50 paper-config model ("
     << speedModel.supportVectors()
     << " support vectors):\n\n| | seconds | paper |\n|---|---|---|\n"
     << "| one core | " << fmt(one, 4) << " | 40 s (one process) |\n| all cores ("
     << omp_get_max_threads() << ") | " << fmt(all, 4)
     << " | 10 s (4 processes) |\n| training the 50-50 model (" << o.maxSamples << " points) | "
     << fmt(trainSeconds5050, 2) << " | about 10 h for a linear SVM on 50K points |\n\n";
  j["speed"] = {{"points", rows.rows()},
                {"support_vectors", speedModel.supportVectors()},
                {"predict_seconds_one_core", one},
                {"predict_seconds_all_cores", all},
                {"train_seconds_50_50", trainSeconds5050}};

  // 6. Ablation table.
  md << "## 6. Ablation\n\nThe paper config, each addition alone on top of it (same SVM: RBF gamma "
        "0.01, C 100, "
        "unscaled), and `best` (hue2 + fpfh-ms + context, standardised, gamma 0.002, C 10). AUC / "
        "AP on the test clouds.\n\n"
     << "| config | split | all | trip1 | trip2 | red | green | mixed "
        "|\n|---|---|---|---|---|---|---|---|\n";
  j["ablation"] = nlohmann::ordered_json::array();
  for (const auto& [name, cfg] : configs)
    for (const char* split : {"50-50", "79-21"}) {
      md << "| " << name << " | " << split;
      for (const char* group : {"all", "trip1", "trip2", "red", "green", "mixed"}) {
        auto it = std::find_if(ablation.begin(), ablation.end(), [&](const Row& r) {
          return r.config == name && r.split == split && r.group == group;
        });
        md << " | " << (it == ablation.end() ? "" : fmt(it->auc) + " / " + fmt(it->ap));
      }
      md << " |\n";
    }
  for (const auto& r : ablation)
    j["ablation"].push_back({{"config", r.config},
                             {"split", r.split},
                             {"group", r.group},
                             {"auc_pr", r.auc},
                             {"average_precision", r.ap}});
  const double total =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  md << "\nReport generated in " << fmt(total, 0) << " s.\n";
  j["seconds"] = total;
  if (auto st = core::writeFileAtomically(o.report + "/report.md", md.str()); !st.ok())
    return failInput(st.error().message());
  if (o.json)
    std::cout << j.dump() << "\n";
  else
    std::cout << "wrote " << o.report << "/report.md and its figures in " << fmt(total, 0)
              << " s\n";
  return kExitOk;
}

}  // namespace

void addReproduceCommand(CLI::App& app, Runner& run) {
  auto opts = std::make_shared<ReproduceOptions>();
  auto* sub = app.add_subcommand("reproduce",
                                 "Run the paper's experiments on a dataset with its 50-50 and "
                                 "79-21 splits; write report.md and figures");
  sub->add_option("--dataset", opts->dataset, "manifest with the paper's splits")->required();
  sub->add_option("--report", opts->report, "output folder")->required();
  sub->add_option("--max-samples", opts->maxSamples, "training sample per model (default 6000)");
  sub->add_option("--selection-samples", opts->selectionSamples,
                  "training sample per model-selection fit (default 2000)");
  sub->add_option("--selection-gammas", opts->selectionGammas,
                  "model selection: gamma values instead of the paper's sweep")
      ->delimiter(',');
  sub->add_option("--selection-Cs", opts->selectionCs,
                  "model selection: C values instead of the paper's sweep")
      ->delimiter(',');
  sub->add_flag("--json", opts->json, "print every number of the report as one JSON object");
  sub->callback([&run, opts] { run = [opts] { return runReproduce(*opts); }; });
}

}  // namespace peduncle::cli
