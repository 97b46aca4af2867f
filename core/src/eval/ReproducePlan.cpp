// The experiments as a plan: one task per model (ReproducePlan.h).

#include "peduncle/core/eval/ReproducePlan.h"

#include <filesystem>
#include <nlohmann/json.hpp>

#include "base/JsonLimits.h"
#include "eval/PlanFiles.h"
#include "peduncle/core/io/Dataset.h"

namespace peduncle::core {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

namespace {

ordered_json curveToJson(const PrCurve& c) {
  ordered_json j;
  j["thresholds"] = c.thresholds;
  j["precision"] = c.precision;
  j["recall"] = c.recall;
  j["points"] = c.points;
  j["positives"] = c.positives;
  j["auc_pr"] = c.aucPr;
  j["average_precision"] = c.averagePrecision;
  j["best_f1"] = c.bestF1;
  j["threshold_at_best_f1"] = c.thresholdAtBestF1;
  return j;
}

PrCurve curveFromJson(const nlohmann::json& j) {
  PrCurve c;
  c.thresholds = j.at("thresholds").get<std::vector<double>>();
  c.precision = j.at("precision").get<std::vector<double>>();
  c.recall = j.at("recall").get<std::vector<double>>();
  if (c.precision.size() != c.thresholds.size() || c.recall.size() != c.thresholds.size())
    throw std::invalid_argument("a curve's thresholds, precision and recall differ in length");
  c.points = detail::jsonInteger<std::size_t>(j.at("points"));
  c.positives = detail::jsonInteger<std::size_t>(j.at("positives"));
  c.aucPr = detail::numberOrNan(j.at("auc_pr"));
  c.averagePrecision = detail::numberOrNan(j.at("average_precision"));
  c.bestF1 = detail::numberOrNan(j.at("best_f1"));
  c.thresholdAtBestF1 = detail::numberOrNan(j.at("threshold_at_best_f1"));
  return c;
}

ordered_json runToJson(const ExperimentRun& r) {
  ordered_json j;
  j["name"] = r.name;
  j["split"] = r.split;
  j["train_clouds"] = r.trainClouds;
  j["test_clouds"] = r.testClouds;
  j["train_points"] = r.trainPoints;
  j["support_vectors"] = r.supportVectors;
  j["train_seconds"] = r.trainSeconds;
  ordered_json groups = ordered_json::object();
  for (const auto& [name, g] : r.groups)
    groups[name] = {
        {"points", g.points}, {"positives", g.positives}, {"curve", curveToJson(g.curve)}};
  j["groups"] = groups;
  return j;
}

ExperimentRun runFromJson(const nlohmann::json& j, const ExperimentTask& task) {
  ExperimentRun r;
  r.name = j.at("name").get<std::string>();
  r.split = j.at("split").get<std::string>();
  if (r.name != task.name || r.split != task.split)
    throw std::invalid_argument("its run is " + r.name + " " + r.split + ", not " + task.name +
                                " " + task.split);
  r.config = task.config;
  r.trainClouds = detail::jsonInteger<std::size_t>(j.at("train_clouds"));
  r.testClouds = detail::jsonInteger<std::size_t>(j.at("test_clouds"));
  r.trainPoints = detail::jsonInteger<std::size_t>(j.at("train_points"));
  r.supportVectors = detail::jsonInteger<std::size_t>(j.at("support_vectors"));
  r.trainSeconds = j.at("train_seconds").get<double>();
  for (const auto& [name, g] : j.at("groups").items()) {
    EvaluationSummary s;
    s.points = detail::jsonInteger<std::size_t>(g.at("points"));
    s.positives = detail::jsonInteger<std::size_t>(g.at("positives"));
    s.curve = curveFromJson(g.at("curve"));
    r.groups[name] = std::move(s);
  }
  return r;
}

ordered_json selectionToJson(const ModelSelection& s) {
  ordered_json j;
  j["train_clouds"] = s.trainClouds;
  j["folds"] = s.folds;
  j["tune_csv"] = s.tuneCsv;
  j["best"] = detail::cellToJson(s.best);
  ordered_json cells = ordered_json::array(), rows = ordered_json::array();
  for (const auto& c : s.cells)
    cells.push_back(detail::cellToJson(c));
  for (const auto& r : s.rows) {
    ordered_json row = detail::rowToJson(r);
    row["cell"] = detail::cellToJson(r.cell);
    rows.push_back(row);
  }
  j["cells"] = cells;
  j["rows"] = rows;
  return j;
}

ModelSelection selectionFromJson(const nlohmann::json& j, const ExperimentTask& task) {
  ModelSelection s;
  s.config = task.config;
  s.trainClouds = detail::jsonInteger<std::size_t>(j.at("train_clouds"));
  s.folds = detail::jsonInteger<int>(j.at("folds"));
  s.tuneCsv = j.at("tune_csv").get<std::string>();
  s.best = detail::cellFromJson(j.at("best"));
  for (const auto& c : j.at("cells"))
    s.cells.push_back(detail::cellFromJson(c));
  for (const auto& r : j.at("rows"))
    s.rows.push_back(detail::rowFromJson(r, detail::cellFromJson(r.at("cell"))));
  return s;
}

ordered_json speedToJson(const SpeedResult& s) {
  ordered_json j;
  j["points"] = s.points;
  j["support_vectors"] = s.supportVectors;
  j["threads"] = s.threads;
  j["predict_seconds_one_core"] = s.predictSecondsOneCore;
  j["predict_seconds_all_cores"] = s.predictSecondsAllCores;
  j["train_seconds"] = s.trainSeconds;
  j["train_points"] = s.trainPoints;
  return j;
}

SpeedResult speedFromJson(const nlohmann::json& j) {
  SpeedResult s;
  s.points = detail::jsonInteger<std::size_t>(j.at("points"));
  s.supportVectors = detail::jsonInteger<std::size_t>(j.at("support_vectors"));
  s.threads = detail::jsonInteger<int>(j.at("threads"));
  s.predictSecondsOneCore = j.at("predict_seconds_one_core").get<double>();
  s.predictSecondsAllCores = j.at("predict_seconds_all_cores").get<double>();
  s.trainSeconds = j.at("train_seconds").get<double>();
  s.trainPoints = detail::jsonInteger<std::size_t>(j.at("train_points"));
  return s;
}

ordered_json taskToJson(const ExperimentTask& t) {
  return {{"section", t.section}, {"name", t.name}, {"split", t.split}};
}

/// A task's needs: the sweep's fits (cells x folds at the selection sample) dominate; a model
/// is one fit at the training sample; features about 1 ms a point when not yet cached.
TaskEstimate estimateReproduceTask(const ExperimentsOptions& o, const Dataset& d) {
  double bytes = 0;
  for (const auto& c : d.clouds) {
    std::error_code ec;
    const auto b = fs::file_size(c.resolvedPath, ec);
    if (!ec)
      bytes += double(b);
  }
  const double points = bytes / 20.0;
  const double cells = o.selectionGammas.empty() && o.selectionCs.empty()
                           ? 48.0
                           : 3.0 * double(std::max<std::size_t>(1, o.selectionGammas.size())) *
                                 double(std::max<std::size_t>(1, o.selectionCs.size()));
  const double sel = double(o.selectionSamples), fit = double(o.maxSamples);
  TaskEstimate e;
  e.seconds =
      120 + points * 1e-3 + std::max(cells * o.selectionFolds * 2e-6 * sel * sel, 2e-6 * fit * fit);
  e.memMb = static_cast<std::size_t>(1024 + 3 * points * 40 * 4.0 / 1e6 + fit * 300.0 / 1e6);
  return e;
}

Result<ReproducePlan> parseReproducePlan(const detail::PlanHead& head) {
  ReproducePlan plan;
  auto& o = plan.options;
  std::string field;
  try {
    const auto j = nlohmann::json::parse(head.text);
    field = "dataset";
    o.manifest = j.at("dataset").get<std::string>();
    field = "work";
    o.workDir = j.at("work").get<std::string>();
    field = "max_samples";
    o.maxSamples = detail::jsonInteger<std::size_t>(j.at("max_samples"));
    field = "selection_samples";
    o.selectionSamples = detail::jsonInteger<std::size_t>(j.at("selection_samples"));
    field = "selection_gammas";
    o.selectionGammas = j.at("selection_gammas").get<std::vector<double>>();
    field = "selection_Cs";
    o.selectionCs = j.at("selection_Cs").get<std::vector<double>>();
    field = "selection_folds";
    o.selectionFolds = detail::jsonInteger<int>(j.at("selection_folds"));
    field = "slurm";
    detail::readPlanSlurm(j, plan.slurm);
    field = "tasks";
    const auto tasks = experimentTasks();
    const auto& listed = j.at("tasks");
    if (!listed.is_array() || listed.size() != tasks.size())
      return Error{head.file(),
                   "field \"tasks\": not the " + std::to_string(tasks.size()) +
                       " experiment models of this version",
                   ErrorKind::Format};
    for (std::size_t i = 0; i < tasks.size(); ++i)
      if (nlohmann::json(taskToJson(tasks[i])) != listed[i])
        return Error{head.file(),
                     "field \"tasks\": entry " + std::to_string(i) + " is not " + tasks[i].name +
                         " " + tasks[i].split,
                     ErrorKind::Format};
  } catch (const std::exception& e) {
    return Error{head.file(), "field \"" + field + "\": " + e.what(), ErrorKind::Format};
  }
  return plan;
}

}  // namespace

Status writeReproducePlan(const std::string& dirIn, ReproducePlan plan) {
  const std::string dir = detail::absolutePath(dirIn);
  auto& o = plan.options;
  o.manifest = detail::absolutePath(o.manifest);
  o.workDir = detail::absolutePath(o.workDir.empty() ? dir : o.workDir);
  auto d = loadManifest(o.manifest);
  if (!d.ok())
    return d.error();
  if (auto st = checkExperimentsDataset(o); !st.ok())
    return st;
  if (auto st = detail::preparePlanFolder(dir); !st.ok())
    return st;
  std::error_code ec;
  fs::create_directories(o.workDir, ec);
  if (ec)
    return Error{o.workDir, "cannot create the report folder: " + ec.message(), ErrorKind::Io};
  ordered_json j;
  j["dataset"] = o.manifest;
  j["work"] = o.workDir;
  j["max_samples"] = o.maxSamples;
  j["selection_samples"] = o.selectionSamples;
  j["selection_gammas"] = o.selectionGammas;
  j["selection_Cs"] = o.selectionCs;
  j["selection_folds"] = o.selectionFolds;
  ordered_json tasks = ordered_json::array();
  for (const auto& t : experimentTasks())
    tasks.push_back(taskToJson(t));
  j["tasks"] = tasks;
  return detail::writePlanFiles(dir, "reproduce", j, tasks.size(), plan.slurm,
                                estimateReproduceTask(o, d.value()), "model");
}

Result<ReproducePlan> readReproducePlan(const std::string& dir) {
  auto loaded = detail::loadPlan(dir, "reproduce", parseReproducePlan);
  if (!loaded.ok())
    return loaded.error();
  return std::move(loaded).value().plan;
}

Result<ExperimentTaskResult> runReproducePlanTask(const std::string& dir, std::size_t index,
                                                  Progress* progress) {
  auto loaded = detail::loadPlan(dir, "reproduce", parseReproducePlan);
  if (!loaded.ok())
    return loaded.error();
  const auto& head = loaded.value().head;
  ExperimentsOptions o = loaded.value().plan.options;
  o.selectionThreads = detail::taskThreads(loaded.value().plan.slurm.cpusPerTask);
  const auto tasks = experimentTasks();
  if (auto st = detail::checkTaskIndex(head, index, tasks.size(), "model"); !st.ok())
    return st.error();
  detail::TaskCell cell(head, "reproduce", index);
  cell.json["task"] = taskToJson(tasks[index]);
  auto r = runExperimentTask(o, index, progress);
  if (!r.ok())
    return cell.fail(r.error());
  const auto& res = r.value();
  if (tasks[index].section == "model_selection")
    cell.json["selection"] = selectionToJson(res.selection);
  else
    cell.json["run"] = runToJson(res.run);
  if (res.hasSpeed)
    cell.json["speed"] = speedToJson(res.speed);
  cell.json["model"] = res.model;
  cell.json["seconds"] = res.seconds;
  if (auto st = cell.finish(); !st.ok())
    return st.error();
  return r;
}

Result<ExperimentsResult> collectReproducePlan(const std::string& dir,
                                               ReproduceCollection* collection) {
  auto loaded = detail::loadPlan(dir, "reproduce", parseReproducePlan);
  if (!loaded.ok())
    return loaded.error();
  ReproduceCollection c;
  c.plan = loaded.value().plan;
  const auto tasks = experimentTasks();
  std::vector<ExperimentTaskResult> results(tasks.size());
  c.status = detail::collectTasks(
      loaded.value().head, tasks.size(), "model",
      [&](std::size_t i, const nlohmann::json& j) {
        return nlohmann::json(taskToJson(tasks[i])) == j.at("task");
      },
      [&](std::size_t i, const nlohmann::json& j) -> std::string {
        ExperimentTaskResult& r = results[i];
        if (tasks[i].section == "model_selection")
          r.selection = selectionFromJson(j.at("selection"), tasks[i]);
        else
          r.run = runFromJson(j.at("run"), tasks[i]);
        r.hasSpeed = j.contains("speed");
        if (r.hasSpeed)
          r.speed = speedFromJson(j.at("speed"));
        r.model = j.at("model").get<std::string>();
        r.seconds = j.at("seconds").get<double>();
        std::error_code ec;
        if (!r.model.empty() && !fs::is_regular_file(r.model, ec))
          return "its model " + r.model + " is missing";
        return {};
      });
  if (collection)
    *collection = c;
  if (!c.status.complete())
    return Error{loaded.value().head.dir, c.status.describe("model"), ErrorKind::Invalid};
  return assembleExperiments(c.plan.options, results);
}

}  // namespace peduncle::core
