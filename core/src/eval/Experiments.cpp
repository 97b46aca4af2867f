#include "peduncle/core/eval/Experiments.h"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <functional>
#include <limits>
#include <optional>
#include <set>

#include "peduncle/core/detector/BatchPredictor.h"
#include "peduncle/core/detector/Detector.h"
#include "peduncle/core/detector/NamedConfig.h"
#include "peduncle/core/detector/Training.h"
#include "peduncle/core/features/FeatureCache.h"
#include "peduncle/core/io/Dataset.h"

namespace peduncle::core {

namespace {

using Clouds = std::vector<const DatasetCloud*>;

/// Everything the experiments share: the options, the feature cache and the progress.
struct Context {
  const ExperimentsOptions& options;
  std::string cache;
  Progress* progress;
  /// Reports nothing, only carries cancellation into training and scoring.
  Progress quiet;
};

/// `e` with `context` in front of its reason and `file` as its file; cancellation stays as is.
Error within(const std::string& file, const std::string& context, const Error& e) {
  if (e.isCancelled())
    return e;
  return e.rephrased(file, context + e.reason);
}

Result<CloudFeatures> featuresOf(const Context& ctx, const DatasetCloud& cloud,
                                 const DetectorConfig& cfg) {
  ReadOptions read;
  read.schema = ctx.options.schema.get();
  return cachedFeatures(cloud.resolvedPath, cfg.features, cfg.preprocess, ctx.cache, nullptr, read);
}

Result<Model> trainOn(Context& ctx, const Clouds& clouds, const DetectorConfig& cfg) {
  TrainingSet set;
  set.dimension = cfg.features.dimension();
  for (const auto* c : clouds) {
    if (isCancelled(ctx.progress))
      return Error::cancelled(ctx.options.manifest);
    auto f = featuresOf(ctx, *c, cfg);
    if (!f.ok())
      return f.error();
    set.append(f.value().features, f.value().labels, c->id, ctx.options.roles);
  }
  TrainOptions t = cfg.train;
  t.maxSamples = ctx.options.maxSamples;
  t.positiveLabel = ctx.options.roles.target;
  t.negativeLabels = ctx.options.roles.negatives;
  t.ignoredLabels = ctx.options.roles.ignored;
  t.labelNames = ctx.options.labelNames;
  return trainModel(set, cfg.features, cfg.preprocess, t, &ctx.quiet);
}

/// Scores of the labelled points of `clouds`, grouped: all, trip<N>, and the colours.
Result<std::map<std::string, EvaluationSummary>> evaluateGroups(Context& ctx, const Model& model,
                                                                const Clouds& clouds,
                                                                const DetectorConfig& cfg) {
  BatchPredictor predictor(model);
  std::map<std::string, LabelledScores> scores;
  for (const auto* c : clouds) {
    auto f = featuresOf(ctx, *c, cfg);
    if (!f.ok())
      return f.error();
    const auto s = predictor.decision(f.value().features, &ctx.quiet);
    if (isCancelled(ctx.progress))
      return Error::cancelled(ctx.options.manifest);
    for (const std::string& g :
         {std::string("all"), evaluationGroup("trip", c->id, c->colour, c->trip), c->colour})
      scores[g].append(s, f.value().labels, ctx.options.roles);
  }
  std::map<std::string, EvaluationSummary> out;
  for (const auto& [g, s] : scores) {
    auto sum = summarise(s);
    if (sum.ok())
      out[g] = std::move(sum).value();
  }
  return out;
}

/// Trains `cfg` on `train` and evaluates it on `test`; the model is kept in `model` if given.
Result<ExperimentRun> runOne(Context& ctx, const std::string& name, const std::string& split,
                             const DetectorConfig& cfg, const Clouds& train, const Clouds& test,
                             std::optional<Model>* model = nullptr) {
  if (isCancelled(ctx.progress))
    return Error::cancelled(ctx.options.manifest);
  auto m = trainOn(ctx, train, cfg);
  if (isCancelled(ctx.progress))
    return Error::cancelled(ctx.options.manifest);
  if (!m.ok())
    return within(ctx.options.workDir, name + " " + split + ": ", m.error());
  auto g = evaluateGroups(ctx, m.value(), test, cfg);
  if (!g.ok())
    return g.error();
  ExperimentRun run;
  run.name = name;
  run.split = split;
  run.config = cfg;
  run.trainClouds = train.size();
  run.testClouds = test.size();
  run.trainPoints = m.value().training.points;
  run.supportVectors = m.value().supportVectors();
  run.trainSeconds = m.value().training.seconds;
  run.groups = std::move(g).value();
  if (model)
    *model = std::move(m).value();
  return run;
}

Clouds filter(const Clouds& in, const std::function<bool(const DatasetCloud&)>& keep) {
  Clouds out;
  for (const auto* c : in)
    if (keep(*c))
      out.push_back(c);
  return out;
}

std::vector<SplitCount> countSplits(const Dataset& d) {
  std::set<int> trips;
  for (const auto& c : d.clouds)
    trips.insert(c.trip);
  std::vector<SplitCount> out;
  for (const auto& [split, s] : d.splits)
    for (int trip : trips)
      for (const char* subset : {"train", "test"}) {
        SplitCount n;
        n.split = split;
        n.subset = subset;
        n.trip = trip;
        const Clouds clouds = d.subset(split, subset).value();
        for (const auto* c : clouds) {
          if (c->trip != trip)
            continue;
          (c->colour == "green" ? n.green : c->colour == "mixed" ? n.mixed : n.red)++;
        }
        out.push_back(n);
      }
  return out;
}

Status selectModel(Context& ctx, const DetectorConfig& paper, const Clouds& redTrain,
                   ModelSelection& out) {
  const auto& o = ctx.options;
  const std::vector<Kernel> kernels = {Kernel::Linear, Kernel::Rbf, Kernel::Poly};
  TuneOptions tune;
  tune.cells = o.selectionGammas.empty() && o.selectionCs.empty()
                   ? paperGrid(kernels)
                   : customGrid(kernels, o.selectionGammas, o.selectionCs, {});
  tune.folds = o.selectionFolds;
  for (const auto* c : redTrain)
    tune.train.push_back({c->id, c->resolvedPath});
  tune.features = paper.features;
  tune.preprocess = paper.preprocess;
  tune.maxSamples = o.selectionSamples;
  tune.threads = o.selectionThreads;
  tune.roles = o.roles;
  tune.labelNames = o.labelNames;
  tune.schema = o.schema;
  tune.outDir = o.workDir + "/model_selection";
  tune.cacheDir = ctx.cache;
  auto tuned = runTune(tune, ctx.progress);
  if (isCancelled(ctx.progress))
    return Error::cancelled(o.manifest);
  if (!tuned.ok())
    return within(o.workDir, "model selection: ", tuned.error());
  out.trainClouds = redTrain.size();
  out.folds = tuneFolds(tune);
  out.config = paper;
  out.cells = tune.cells;
  out.rows = tuned.value().rows;
  out.best = tuned.value().best;
  out.tuneCsv = tune.outDir + "/tune.csv";
  return {};
}

/// Features of the first (up to) `limit` points of `clouds`, one matrix.
Result<FeatureMatrix> firstRows(const Context& ctx, const Clouds& clouds, const DetectorConfig& cfg,
                                std::size_t limit) {
  const auto dim = static_cast<std::size_t>(cfg.features.dimension());
  std::vector<float> values;
  for (const auto* c : clouds) {
    auto f = featuresOf(ctx, *c, cfg);
    if (!f.ok())
      return f.error();
    const auto& v = f.value().features.values;
    values.insert(values.end(), v.data(), v.data() + v.size());
    if (values.size() >= limit * dim)
      break;
  }
  values.resize(std::min(values.size(), limit * dim));
  FeatureMatrix rows;
  rows.values =
      Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
          values.data(), static_cast<Eigen::Index>(values.size() / dim),
          static_cast<Eigen::Index>(dim));
  return rows;
}

double secondsToPredict(const Model& model, const FeatureMatrix& rows, int threads) {
  BatchPredictor p(model);
  p.setThreads(threads);
  const auto t0 = std::chrono::steady_clock::now();
  const auto s = p.decision(rows);
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// The means, the best cell per kernel and the paper setting's mean, from the cells and rows.
void summariseSelection(ModelSelection& out) {
  out.means = meanAucPerCell(out.cells, out.rows);
  out.perKernel.clear();
  for (Kernel k : {Kernel::Linear, Kernel::Rbf, Kernel::Poly}) {
    std::size_t bestCell = out.cells.size();
    for (std::size_t c = 0; c < out.cells.size(); ++c)
      if (out.cells[c].kernel == k &&
          (bestCell == out.cells.size() || out.means[c] > out.means[bestCell]))
        bestCell = c;
    if (bestCell == out.cells.size())
      continue;
    out.perKernel.push_back({k, out.cells[bestCell], out.means[bestCell]});
  }
  out.paperSettingMeanAucPr = std::numeric_limits<double>::quiet_NaN();
  const auto& svm = out.config.train.svm;
  for (std::size_t c = 0; c < out.cells.size(); ++c)
    if (out.cells[c].kernel == svm.kernel && out.cells[c].gamma == svm.gamma &&
        out.cells[c].C == svm.C)
      out.paperSettingMeanAucPr = out.means[c];
}

Result<Dataset> loadChecked(const ExperimentsOptions& o) {
  auto loaded = loadManifest(o.manifest);
  if (!loaded.ok())
    return loaded.error();
  const Dataset& d = loaded.value();
  for (const char* split : {"50-50", "79-21"})
    if (!d.splits.count(split))
      return Error(o.manifest,
                   "the manifest has no '" + std::string(split) +
                       "' split (the synthetic paper preset has both)",
                   ErrorKind::Invalid);
  auto isRed = [](const DatasetCloud& c) { return c.colour == "red"; };
  const Clouds redTrain = filter(d.subset("50-50", "train").value(), isRed);
  const Clouds redTest = filter(d.subset("50-50", "test").value(), isRed);
  if (redTrain.size() < 2 || redTest.empty())
    return Error(o.manifest,
                 "the 50-50 split needs at least 2 red training clouds and 1 red test cloud "
                 "(model selection and the feature study use red peppers only); it has " +
                     std::to_string(redTrain.size()) + " and " + std::to_string(redTest.size()),
                 ErrorKind::Invalid);
  return loaded;
}

/// Where task `index` of the local run sits in its progress: the sweep takes the most.
std::pair<double, double> taskProgressRange(std::size_t index) {
  if (index == 0)
    return {0.02, 0.4};
  if (index <= 4)
    return {0.42 + 0.02 * double(index - 1), 0.42 + 0.02 * double(index)};
  const double step = 0.4 / 10.0;
  return {0.5 + step * double(index - 5), 0.5 + step * double(index - 4)};
}

}  // namespace

std::vector<ExperimentTask> experimentTasks() {
  const auto paper = namedConfig("paper").value();
  std::vector<ExperimentTask> tasks;
  tasks.push_back({"model_selection", "model selection", "50-50", paper});
  for (const char* list : {"hsv", "hsv,fpfh"})
    for (Kernel k : {Kernel::Linear, Kernel::Rbf}) {
      DetectorConfig cfg = paper;
      cfg.features = FeatureConfig::fromList(list).value();
      cfg.train.svm.kernel = k;
      tasks.push_back({"features_red", std::string(list) + " " + kernelName(k), "50-50", cfg});
    }
  std::vector<std::pair<std::string, DetectorConfig>> configs = {{"paper", paper}};
  for (const auto& [name, list] :
       std::vector<std::pair<std::string, std::string>>{{"paper+hue2", "hue2,fpfh"},
                                                        {"paper+fpfh-ms", "hsv,fpfh-ms"},
                                                        {"paper+context", "hsv,fpfh,context"}}) {
    DetectorConfig cfg = paper;
    cfg.features = FeatureConfig::fromList(list).value();
    configs.emplace_back(name, cfg);
  }
  configs.emplace_back("best", namedConfig("best").value());
  for (const auto& [name, cfg] : configs)
    for (const char* split : {"50-50", "79-21"})
      tasks.push_back({"ablation", name, split, cfg});
  return tasks;
}

Status checkExperimentsDataset(const ExperimentsOptions& o) {
  auto d = loadChecked(o);
  if (!d.ok())
    return d.error();
  return {};
}

Result<ExperimentTaskResult> runExperimentTask(const ExperimentsOptions& o, std::size_t index,
                                               Progress* progress) {
  const auto started = std::chrono::steady_clock::now();
  const auto tasks = experimentTasks();
  if (index >= tasks.size())
    return Error(o.manifest, "the experiments have no task " + std::to_string(index),
                 ErrorKind::Invalid);
  const ExperimentTask& task = tasks[index];
  auto loaded = loadChecked(o);
  if (!loaded.ok())
    return loaded.error();
  const Dataset& d = loaded.value();
  const std::string cache = featureCacheDir(o.workDir);
  if (auto made = createFeatureCacheDir(cache); !made.ok())
    return made.error();
  Context ctx{o, cache, progress, Progress({}, progress)};
  auto isRed = [](const DatasetCloud& c) { return c.colour == "red"; };
  const Clouds train = d.subset(task.split, "train").value();
  const Clouds test = d.subset(task.split, "test").value();
  ExperimentTaskResult out;
  if (task.section == "model_selection") {
    reportProgress(progress, 0.0, "Model selection (red peppers)");
    if (auto st = selectModel(ctx, task.config, filter(train, isRed), out.selection); !st.ok())
      return st.error();
  } else {
    reportProgress(progress, 0.0,
                   task.section == "ablation" ? "Ablation " + task.name + " " + task.split
                                              : std::string("Features on red peppers"));
    const bool red = task.section == "features_red";
    const bool is5050 = task.split == "50-50";
    const bool keep =
        task.section == "ablation" && is5050 && (task.name == "paper" || task.name == "best");
    std::optional<Model> model;
    auto run = runOne(ctx, task.name, task.split, task.config, red ? filter(train, isRed) : train,
                      red ? filter(test, isRed) : test, keep ? &model : nullptr);
    if (!run.ok())
      return run.error();
    if (red && !run.value().group("all"))
      return Error(o.manifest, "the red test clouds of the 50-50 split have no labelled points",
                   ErrorKind::Invalid);
    out.run = std::move(run).value();
    if (keep) {
      // The 50-50 models, for what comes after the experiments (reproduce's cut poses).
      std::error_code ec;
      std::filesystem::create_directories(o.workDir + "/models", ec);
      out.model = o.workDir + "/models/" + task.name + "-50-50.model";
      if (auto st = model->save(out.model); !st.ok())
        return st.error();
    }
    if (keep && task.name == "paper") {
      // 5. Speed: the paper's 6,094 points (or as many as the 50-50 test clouds have).
      reportProgress(progress, 0.95, "Speed");
      auto rows = firstRows(ctx, test, task.config, 6094);
      if (!rows.ok())
        return rows.error();
      if (isCancelled(progress))
        return Error::cancelled(o.manifest);
      SpeedResult& speed = out.speed;
      out.hasSpeed = true;
      speed.points = static_cast<std::size_t>(rows.value().rows());
      speed.supportVectors = model->supportVectors();
      speed.threads = omp_get_max_threads();
      speed.predictSecondsOneCore = secondsToPredict(*model, rows.value(), 1);
      speed.predictSecondsAllCores = secondsToPredict(*model, rows.value(), 0);
      speed.trainSeconds = out.run.trainSeconds;
      speed.trainPoints = out.run.trainPoints;
    }
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return out;
}

Result<ExperimentsResult> assembleExperiments(const ExperimentsOptions& o,
                                              const std::vector<ExperimentTaskResult>& results) {
  const auto tasks = experimentTasks();
  if (results.size() != tasks.size())
    return Error(o.workDir,
                 "the experiments have " + std::to_string(tasks.size()) + " tasks, not " +
                     std::to_string(results.size()),
                 ErrorKind::Invalid);
  auto loaded = loadChecked(o);
  if (!loaded.ok())
    return loaded.error();
  const Dataset& d = loaded.value();
  ExperimentsResult result;
  result.datasetName = d.name;
  result.clouds = d.clouds.size();
  result.splitCounts = countSplits(d);
  bool speed = false;
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    const auto& t = tasks[i];
    const auto& r = results[i];
    result.seconds += r.seconds;
    if (t.section == "model_selection") {
      result.modelSelection = r.selection;
      summariseSelection(result.modelSelection);
      continue;
    }
    (t.section == "ablation" ? result.ablation : result.featuresRed).push_back(r.run);
    if (!r.model.empty())
      result.models[t.name] = r.model;
    if (r.hasSpeed) {
      result.speed = r.speed;
      speed = true;
    }
  }
  if (!speed || !result.run("paper", "50-50"))
    return Error(o.workDir, "the paper 50-50 task's results are missing", ErrorKind::Invalid);
  return result;
}

const EvaluationSummary* ExperimentRun::group(const std::string& groupName) const {
  const auto it = groups.find(groupName);
  return it == groups.end() ? nullptr : &it->second;
}

const ExperimentRun* ExperimentsResult::run(const std::string& config,
                                            const std::string& split) const {
  for (const auto& r : ablation)
    if (r.name == config && r.split == split)
      return &r;
  return nullptr;
}

Result<ExperimentsResult> runExperiments(const ExperimentsOptions& o, Progress* progress) {
  const auto start = std::chrono::steady_clock::now();
  if (auto st = checkExperimentsDataset(o); !st.ok())
    return st.error();
  const std::size_t count = experimentTasks().size();
  std::vector<ExperimentTaskResult> results;
  for (std::size_t i = 0; i < count; ++i) {
    if (isCancelled(progress))
      return Error::cancelled(o.manifest);
    const auto [from, to] = taskProgressRange(i);
    SubProgress part(progress, from, to);
    auto r = runExperimentTask(o, i, part.get());
    if (!r.ok())
      return r.error();
    results.push_back(std::move(r).value());
  }
  auto result = assembleExperiments(o, results);
  if (!result.ok())
    return result.error();
  reportProgress(progress, 1.0, "Experiments done");
  result.value().seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace peduncle::core
