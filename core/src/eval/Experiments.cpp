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
  tune.roles = o.roles;
  tune.labelNames = o.labelNames;
  tune.schema = o.schema;
  tune.outDir = o.workDir + "/model_selection";
  tune.cacheDir = ctx.cache;
  SubProgress tuneProgress(ctx.progress, 0.02, 0.4);
  auto tuned = runTune(tune, tuneProgress.get());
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
  out.means = meanAucPerCell(tune.cells, out.rows);
  out.tuneCsv = tune.outDir + "/tune.csv";
  for (Kernel k : kernels) {
    std::size_t bestCell = tune.cells.size();
    for (std::size_t c = 0; c < tune.cells.size(); ++c)
      if (tune.cells[c].kernel == k &&
          (bestCell == tune.cells.size() || out.means[c] > out.means[bestCell]))
        bestCell = c;
    if (bestCell == tune.cells.size())
      continue;
    out.perKernel.push_back({k, tune.cells[bestCell], out.means[bestCell]});
  }
  out.paperSettingMeanAucPr = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t c = 0; c < tune.cells.size(); ++c)
    if (tune.cells[c].kernel == paper.train.svm.kernel &&
        tune.cells[c].gamma == paper.train.svm.gamma && tune.cells[c].C == paper.train.svm.C)
      out.paperSettingMeanAucPr = out.means[c];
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

}  // namespace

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
  const std::string cache = featureCacheDir(o.workDir);
  if (auto made = createFeatureCacheDir(cache); !made.ok())
    return made.error();
  Context ctx{o, cache, progress, Progress({}, progress)};
  const auto paper = namedConfig("paper").value();
  const auto best = namedConfig("best").value();
  ExperimentsResult result;
  result.datasetName = d.name;
  result.clouds = d.clouds.size();
  result.splitCounts = countSplits(d);
  const auto train5050 = d.subset("50-50", "train").value();
  const auto test5050 = d.subset("50-50", "test").value();
  auto isRed = [](const DatasetCloud& c) { return c.colour == "red"; };

  // 1. Model selection on red peppers only.
  reportProgress(progress, 0.02, "Model selection (red peppers)");
  const Clouds redTrain = filter(train5050, isRed);
  const Clouds redTest = filter(test5050, isRed);
  if (redTrain.size() < 2 || redTest.empty())
    return Error(o.manifest,
                 "the 50-50 split needs at least 2 red training clouds and 1 red test cloud "
                 "(model selection and the feature study use red peppers only); it has " +
                     std::to_string(redTrain.size()) + " and " + std::to_string(redTest.size()),
                 ErrorKind::Invalid);
  if (auto st = selectModel(ctx, paper, redTrain, result.modelSelection); !st.ok())
    return st.error();

  // 2. Features on red peppers: HSV vs HSV+FPFH x linear vs RBF.
  reportProgress(progress, 0.42, "Features on red peppers");
  for (const char* list : {"hsv", "hsv,fpfh"})
    for (Kernel k : {Kernel::Linear, Kernel::Rbf}) {
      DetectorConfig cfg = paper;
      cfg.features = FeatureConfig::fromList(list).value();
      cfg.train.svm.kernel = k;
      auto run =
          runOne(ctx, std::string(list) + " " + kernelName(k), "50-50", cfg, redTrain, redTest);
      if (!run.ok())
        return run.error();
      if (!run.value().group("all"))
        return Error(o.manifest, "the red test clouds of the 50-50 split have no labelled points",
                     ErrorKind::Invalid);
      result.featuresRed.push_back(std::move(run).value());
    }

  // 3, 4 and 6: the paper config per split (per trip, per colour) and the ablation.
  std::vector<std::pair<std::string, DetectorConfig>> configs = {{"paper", paper}};
  for (const auto& [name, list] :
       std::vector<std::pair<std::string, std::string>>{{"paper+hue2", "hue2,fpfh"},
                                                        {"paper+fpfh-ms", "hsv,fpfh-ms"},
                                                        {"paper+context", "hsv,fpfh,context"}}) {
    DetectorConfig cfg = paper;
    cfg.features = FeatureConfig::fromList(list).value();
    configs.emplace_back(name, cfg);
  }
  configs.emplace_back("best", best);
  std::optional<Model> paperModel5050;  // reused for the speed section
  std::optional<Model> bestModel5050;
  std::size_t step = 0;
  for (const auto& [name, cfg] : configs)
    for (const char* split : {"50-50", "79-21"}) {
      reportProgress(progress, 0.5 + 0.4 * double(step++) / double(configs.size() * 2),
                     "Ablation " + name + " " + split);
      const bool is5050 = std::string(split) == "50-50";
      std::optional<Model>* keep = !is5050           ? nullptr
                                   : name == "paper" ? &paperModel5050
                                   : name == "best"  ? &bestModel5050
                                                     : nullptr;
      const Clouds train = d.subset(split, "train").value(), test = d.subset(split, "test").value();
      auto run = runOne(ctx, name, split, cfg, train, test, keep);
      if (!run.ok())
        return run.error();
      result.ablation.push_back(std::move(run).value());
    }

  // The 50-50 models, for what comes after the experiments (reproduce's cut poses).
  std::error_code ec;
  std::filesystem::create_directories(o.workDir + "/models", ec);
  for (const auto& [name, model] :
       {std::pair<std::string, const std::optional<Model>*>{"paper", &paperModel5050},
        {"best", &bestModel5050}}) {
    if (!*model)
      continue;
    const std::string path = o.workDir + "/models/" + name + "-50-50.model";
    if (auto st = (*model)->save(path); !st.ok())
      return st.error();
    result.models[name] = path;
  }

  // 5. Speed: the paper's 6,094 points (or as many as the 50-50 test clouds have).
  reportProgress(progress, 0.92, "Speed");
  auto rows = firstRows(ctx, test5050, paper, 6094);
  if (!rows.ok())
    return rows.error();
  if (isCancelled(progress))
    return Error::cancelled(o.manifest);
  const ExperimentRun& paperRun = *result.run("paper", "50-50");
  SpeedResult& speed = result.speed;
  speed.points = static_cast<std::size_t>(rows.value().rows());
  speed.supportVectors = paperModel5050->supportVectors();
  speed.threads = omp_get_max_threads();
  speed.predictSecondsOneCore = secondsToPredict(*paperModel5050, rows.value(), 1);
  speed.predictSecondsAllCores = secondsToPredict(*paperModel5050, rows.value(), 0);
  speed.trainSeconds = paperRun.trainSeconds;
  speed.trainPoints = paperRun.trainPoints;
  reportProgress(progress, 1.0, "Experiments done");
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace peduncle::core
