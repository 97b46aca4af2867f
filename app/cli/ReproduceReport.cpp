#include "ReproduceReport.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "peduncle/core/base/AtomicFile.h"
#include "peduncle/core/eval/PaperReference.h"
#include "peduncle/plot/Heatmap.h"
#include "peduncle/plot/PrChart.h"

namespace peduncle::cli {

namespace {

std::string fmt(double v, int digits = 3) {
  char b[32];
  std::snprintf(b, sizeof(b), "%.*f", digits, v);
  return b;
}

/// A parameter as a person writes it: 0.01, 100, 0.002.
std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

/// "hsv,fpfh-ms,context" as "hsv + fpfh-ms + context".
std::string featureWords(const core::FeatureConfig& features) {
  std::string out;
  for (char c : features.toList())
    out += c == ',' ? std::string(" + ") : std::string(1, c);
  return out;
}

/// "RBF gamma 0.01, C 100"; linear has no gamma: "linear C 100".
std::string svmWords(core::Kernel kernel, double gamma, double C) {
  const std::string k = kernel == core::Kernel::Rbf ? "RBF" : core::kernelName(kernel);
  return kernel == core::Kernel::Linear ? k + " C " + num(C)
                                        : k + " gamma " + num(gamma) + ", C " + num(C);
}
std::string svmWords(const core::SvmParams& svm) {
  return svmWords(svm.kernel, svm.gamma, svm.C);
}

std::string paperText(const std::string& group) {
  const core::PaperValue* v = core::paperReference().aucOf(group);
  return v ? v->text : "";
}

/// A PR chart of some groups of one run, in the given order (groups without points left out).
core::Status chartOfGroups(const std::string& path, const std::string& title,
                           const core::ExperimentRun& run,
                           std::initializer_list<const char*> groups) {
  std::vector<plot::PrSeries> series;
  for (const char* g : groups)
    if (const auto* s = run.group(g))
      series.push_back({g, &s->curve});
  return plot::renderPrChart(path, title, series);
}

void datasetSection(std::ostringstream& md, const core::ExperimentsResult& r) {
  const auto& ref = core::paperReference();
  md << "## The dataset\n\nClouds per split, field trip and subset (red / green / mixed), beside "
        "the paper's Tables I-III:\n\n| split | trip | subset | here | paper "
        "|\n|---|---|---|---|---|\n";
  for (const auto& n : r.splitCounts) {
    if (n.split != "50-50" && n.split != "79-21")
      continue;
    std::string paper;
    for (const auto& p : ref.splitCounts)
      if (p.split == n.split && p.trip == n.trip && p.subset == n.subset)
        paper = std::to_string(p.red) + " / " + std::to_string(p.green) + " / " +
                std::to_string(p.mixed);
    md << "| " << n.split << " | " << n.trip << " | " << n.subset << " | " << n.red << " / "
       << n.green << " / " << n.mixed << " | " << paper << " |\n";
  }
  md << "\n";
}

core::Status modelSelectionSection(std::ostringstream& md, nlohmann::ordered_json& j,
                                   const core::ExperimentsOptions& o,
                                   const core::ModelSelection& ms) {
  const auto& ref = core::paperReference();
  std::size_t perKernel = 0;
  for (const auto& c : ms.cells)
    perKernel += c.kernel == core::Kernel::Rbf ? 1 : 0;
  md << "## 1. Model selection on red peppers\n\n"
     << ms.trainClouds << " red clouds of the 50-50 training set, " << ms.folds
     << " folds grouped by cloud, the paper's features (" << featureWords(ms.config.features)
     << ", unscaled); " << perKernel
     << " settings per kernel. Full table: `model_selection/tune.csv`.\n\n"
     << "| kernel | best setting | mean validation AUC | paper |\n|---|---|---|---|\n";
  j["model_selection"] = nlohmann::ordered_json::object();
  for (const auto& k : ms.perKernel) {
    md << "| " << core::kernelName(k.kernel) << " | gamma " << k.cell.gamma << ", C " << k.cell.C
       << " | " << fmt(k.meanAucPr) << " | "
       << (k.kernel == ref.selectionKernel
               ? ref.selectionAuc.text + " (gamma " + num(ref.selectionGamma) + ", C " +
                     num(ref.selectionC) + ")"
               : "")
       << " |\n";
    j["model_selection"][core::kernelName(k.kernel)] = {
        {"gamma", k.cell.gamma}, {"C", k.cell.C}, {"mean_auc_pr", k.meanAucPr}};
  }
  j["model_selection"]["paper_setting_mean_auc_pr"] = ms.paperSettingMeanAucPr;
  if (auto st = plot::renderTuneHeatmaps(o.workDir + "/model_selection/heatmap.png", ms.cells,
                                         ms.rows, ms.best);
      !st.ok())
    return st;
  md << "\nThe paper's choice ("
     << svmWords(ref.selectionKernel, ref.selectionGamma, ref.selectionC) << ", "
     << ref.selectionAuc.where << ") "
     << (std::isnan(ms.paperSettingMeanAucPr) ? std::string("is not in this grid")
                                              : "scores " + fmt(ms.paperSettingMeanAucPr) + " here")
     << ".\n\n![model selection](model_selection/heatmap.png)\n\n";
  return {};
}

core::Status featuresSection(std::ostringstream& md, nlohmann::ordered_json& j,
                             const core::ExperimentsOptions& o,
                             const std::vector<core::ExperimentRun>& runs) {
  const auto& ref = core::paperReference();
  std::string settings;
  for (const auto& run : runs) {
    const std::string words = svmWords(run.config.train.svm);
    if (settings.find(words) == std::string::npos)
      settings += (settings.empty() ? "" : "; ") + words;
  }
  md << "## 2. Features on red peppers\n\nTrained on the red clouds of the 50-50 training set, "
        "tested on its red test clouds. "
     << settings << ".\n\n| features | kernel | AUC | AP |\n|---|---|---|---|\n";
  j["features_red"] = nlohmann::ordered_json::array();
  std::vector<plot::PrSeries> series;
  for (const auto& run : runs) {
    const auto& s = *run.group("all");
    const std::string list = run.config.features.toList();
    const char* kernel = core::kernelName(run.config.train.svm.kernel);
    md << "| " << list << " | " << kernel << " | " << fmt(s.curve.aucPr) << " | "
       << fmt(s.curve.averagePrecision) << " |\n";
    j["features_red"].push_back({{"features", list},
                                 {"kernel", kernel},
                                 {"auc_pr", s.curve.aucPr},
                                 {"average_precision", s.curve.averagePrecision}});
    series.push_back({run.name, &s.curve});
  }
  if (auto st = plot::renderPrChart(o.workDir + "/fig_features_red.png",
                                    "Red peppers: features and kernels", series);
      !st.ok())
    return st;
  md << "\n![features](fig_features_red.png)\n\nThe paper (" << ref.featureFindingWhere
     << "): " << ref.featureFinding << ".\n\n";
  return {};
}

core::Status splitsSection(std::ostringstream& md, const core::ExperimentsOptions& o,
                           const core::ExperimentsResult& r) {
  md << "## 3. The 50-50 and 79-21 splits, per field trip (paper config)\n\n";
  for (const char* split : {"50-50", "79-21"}) {
    const core::ExperimentRun* run = r.run("paper", split);
    if (!run)
      continue;
    md << "| split | group | AUC | AP | points | peduncle | paper "
          "|\n|---|---|---|---|---|---|---|\n";
    for (const char* group : {"all", "trip1", "trip2"}) {
      const auto* s = run->group(group);
      if (!s)
        continue;
      md << "| " << split << " | " << group << " | " << fmt(s->curve.aucPr) << " | "
         << fmt(s->curve.averagePrecision) << " | " << s->points << " | " << s->positives << " | "
         << paperText(group) << " |\n";
    }
    const std::string fig = std::string("fig_split_") + split + ".png";
    if (auto st =
            chartOfGroups(o.workDir + "/" + fig, std::string("Split ") + split + ", paper config",
                          *run, {"all", "trip1", "trip2"});
        !st.ok())
      return st;
    md << "\n![" << split << "](" << fig << ")\n\n";
  }
  md << "The paper's numbers: " << core::paperReference().groupAuc.at("trip1").where << ".\n\n";
  return {};
}

core::Status colourSection(std::ostringstream& md, const core::ExperimentsOptions& o,
                           const core::ExperimentsResult& r) {
  md << "## 4. Per colour with the 50-50 model (paper config)\n\n| colour | AUC | AP | points | "
        "peduncle | paper |\n|---|---|---|---|---|---|\n";
  const core::ExperimentRun* run = r.run("paper", "50-50");
  if (!run)
    return {};
  for (const char* group : {"red", "green", "mixed"}) {
    const auto* s = run->group(group);
    if (!s)
      continue;
    md << "| " << group << " | " << fmt(s->curve.aucPr) << " | " << fmt(s->curve.averagePrecision)
       << " | " << s->points << " | " << s->positives << " | " << paperText(group) << " |\n";
  }
  if (auto st = chartOfGroups(o.workDir + "/fig_colour.png", "Per colour, 50-50, paper config",
                              *run, {"red", "green", "mixed"});
      !st.ok())
    return st;
  md << "\n![colour](fig_colour.png)\n\nThe paper's numbers: "
     << core::paperReference().groupAuc.at("green").where << ".\n\n";
  return {};
}

void speedSection(std::ostringstream& md, nlohmann::ordered_json& j, const core::SpeedResult& s) {
  const auto& ref = core::paperReference();
  md << "## 5. Speed\n\nPredicting " << s.points << " points with the 50-50 paper-config model ("
     << s.supportVectors << " support vectors; the paper timed " << ref.predictPoints << " points, "
     << ref.predictOneProcess.where << "):\n\n| | seconds | paper |\n|---|---|---|\n"
     << "| one core | " << fmt(s.predictSecondsOneCore, 4) << " | " << ref.predictOneProcess.text
     << " |\n| all cores (" << s.threads << ") | " << fmt(s.predictSecondsAllCores, 4) << " | "
     << ref.predictFourProcesses.text << " |\n| training the 50-50 model (" << s.trainPoints
     << " points) | " << fmt(s.trainSeconds, 2) << " | " << ref.trainLinear.text << " |\n\n";
  j["speed"] = {{"points", s.points},
                {"support_vectors", s.supportVectors},
                {"predict_seconds_one_core", s.predictSecondsOneCore},
                {"predict_seconds_all_cores", s.predictSecondsAllCores},
                {"train_seconds_50_50", s.trainSeconds}};
}

void ablationSection(std::ostringstream& md, nlohmann::ordered_json& j,
                     const core::ExperimentsResult& r) {
  const core::ExperimentRun* paper = r.run("paper", "50-50");
  const core::ExperimentRun* best = r.run("best", "50-50");
  md << "## 6. Ablation\n\nThe paper config, each addition alone on top of it (same SVM: "
     << (paper ? svmWords(paper->config.train.svm) : std::string()) << ", "
     << (paper && paper->config.train.standardise ? "standardised" : "unscaled") << "), and `best`";
  if (best)
    md << " (" << featureWords(best->config.features) << ", "
       << (best->config.train.standardise ? "standardised" : "unscaled") << ", gamma "
       << num(best->config.train.svm.gamma) << ", C " << num(best->config.train.svm.C) << ")";
  md << ". AUC / AP on the test clouds.\n\n"
     << "| config | split | all | trip1 | trip2 | red | green | mixed "
        "|\n|---|---|---|---|---|---|---|---|\n";
  j["ablation"] = nlohmann::ordered_json::array();
  for (const auto& run : r.ablation) {
    md << "| " << run.name << " | " << run.split;
    for (const char* group : {"all", "trip1", "trip2", "red", "green", "mixed"}) {
      const auto* s = run.group(group);
      md << " | " << (s ? fmt(s->curve.aucPr) + " / " + fmt(s->curve.averagePrecision) : "");
    }
    md << " |\n";
  }
  for (const auto& run : r.ablation)
    for (const auto& [group, s] : run.groups)
      j["ablation"].push_back({{"config", run.name},
                               {"split", run.split},
                               {"group", group},
                               {"auc_pr", s.curve.aucPr},
                               {"average_precision", s.curve.averagePrecision}});
}

void cutPoseSection(std::ostringstream& md, nlohmann::ordered_json& j,
                    const std::vector<CutPoseRow>& rows) {
  md << "## 7. Cut poses\n\n";
  if (rows.empty() || rows.front().clouds == 0) {
    md << "The 50-50 test clouds have no truth files (`NAME.truth.json`), so there is no cut to "
          "compare with.\n\n";
    return;
  }
  md << "`peduncle cutpose` with each 50-50 model on the " << rows.front().clouds
     << " test clouds that have truth files (fruit from the painted pepper labels, default "
        "threshold and cut distance). A cut succeeds within the stalk's radius + 4 mm of the "
        "true centreline, between fruit and stem, axis within 20 degrees; peppers whose "
        "peduncle is at least half visible count (see docs/CUTPOSE.md).\n\n"
     << "| config | cut success | counted | median distance (mm) | median axis error (deg) | "
        "hidden peduncles | of them cut anyway |\n|---|---|---|---|---|---|---|\n";
  for (const auto& row : rows) {
    const auto& s = row.summary;
    md << "| " << row.config << " | " << fmt(100.0 * s.successRate, 1) << " % (" << s.succeeded
       << ") | " << s.counted << " | " << fmt(s.medianDistanceMm, 1) << " | "
       << fmt(s.medianAxisDegrees, 1) << " | " << s.hidden << " | " << s.hiddenGuessed << " |\n";
    j["cut_poses"][row.config] = {{"clouds", row.clouds},
                                  {"counted", s.counted},
                                  {"succeeded", s.succeeded},
                                  {"success_rate", s.successRate},
                                  {"median_distance_mm", s.medianDistanceMm},
                                  {"median_axis_error_deg", s.medianAxisDegrees},
                                  {"hidden", s.hidden},
                                  {"hidden_guessed", s.hiddenGuessed}};
  }
  md << "\n";
}

}  // namespace

core::Result<nlohmann::ordered_json> writeReproduceReport(
    const core::ExperimentsOptions& o, const core::ExperimentsResult& r,
    const std::vector<CutPoseRow>& cutPoses, std::chrono::steady_clock::time_point started) {
  nlohmann::ordered_json j;
  std::ostringstream md;
  md << "# Peduncle Studio: the paper's experiments reproduced\n\n"
     << "Dataset: `" << std::filesystem::path(o.manifest).filename().string() << "` (" << r.clouds
     << " clouds, \"" << r.datasetName
     << "\"). AUC = trapezoidal area under the precision-recall curve; "
     << "AP = average precision. Fixed seeds: the numbers are the same on every run (timings "
        "aside). "
     << "Training is capped at a stratified sample of " << o.maxSamples
     << " labelled points per model (" << o.selectionSamples
     << " per fit in the model-selection sweep) to stay within minutes on 2 cores.\n\n";
  datasetSection(md, r);
  if (auto st = modelSelectionSection(md, j, o, r.modelSelection); !st.ok())
    return st.error();
  if (auto st = featuresSection(md, j, o, r.featuresRed); !st.ok())
    return st.error();
  if (auto st = splitsSection(md, o, r); !st.ok())
    return st.error();
  if (auto st = colourSection(md, o, r); !st.ok())
    return st.error();
  speedSection(md, j, r.speed);
  ablationSection(md, j, r);
  cutPoseSection(md, j, cutPoses);
  const double total =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  md << "\nReport generated in " << fmt(total, 0) << " s.\n";
  j["seconds"] = total;
  if (auto st = core::writeFileAtomically(o.workDir + "/report.md", md.str()); !st.ok())
    return st.error();
  return j;
}

}  // namespace peduncle::cli
