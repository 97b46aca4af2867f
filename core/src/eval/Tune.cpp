#include "peduncle/core/eval/Tune.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include <unistd.h>

#include "peduncle/core/base/AtomicFile.h"
#include "peduncle/core/base/Random.h"
#include "peduncle/core/detector/BatchPredictor.h"
#include "peduncle/core/detector/Training.h"
#include "peduncle/core/eval/Evaluate.h"
#include "peduncle/core/features/FeatureCache.h"

namespace peduncle::core {

std::vector<TuneCell> customGrid(const std::vector<Kernel>& kernels,
                                 const std::vector<double>& gammas, const std::vector<double>& Cs,
                                 const std::vector<int>& degrees) {
  const std::vector<double> g = gammas.empty() ? std::vector<double>{1e-3, 1e-2, 1e-1, 1} : gammas;
  const std::vector<double> c = Cs.empty() ? std::vector<double>{1, 10, 100, 1000} : Cs;
  const std::vector<int> d = degrees.empty() ? std::vector<int>{3} : degrees;
  std::vector<TuneCell> cells;
  for (Kernel k : kernels) {
    if (k == Kernel::Linear) {
      for (double C : c)
        cells.push_back({k, 0.0, C, 3});
      continue;
    }
    for (int degree : k == Kernel::Poly ? d : std::vector<int>{3})
      for (double gamma : g)
        for (double C : c)
          cells.push_back({k, gamma, C, degree});
  }
  return cells;
}

std::vector<TuneCell> paperGrid(const std::vector<Kernel>& kernels) {
  std::vector<TuneCell> cells;
  for (Kernel k : kernels) {
    if (k == Kernel::Linear) {
      for (int i = 0; i < 16; ++i)
        cells.push_back({k, 0.0, std::pow(10.0, -3.0 + 7.0 * i / 15.0), 3});
    } else {
      auto some = customGrid({k}, {}, {}, {});
      cells.insert(cells.end(), some.begin(), some.end());
    }
  }
  return cells;
}

std::vector<TuneCell> libsvmGrid(const std::vector<Kernel>& kernels) {
  std::vector<double> gammas, Cs;
  for (int e = 3; e >= -15; e -= 2)
    gammas.push_back(std::ldexp(1.0, e));
  for (int e = -5; e <= 15; e += 2)
    Cs.push_back(std::ldexp(1.0, e));
  return customGrid(kernels, gammas, Cs, {});
}

std::vector<int> groupedFolds(std::size_t clouds, int folds, uint32_t seed) {
  std::vector<std::size_t> order(clouds);
  for (std::size_t i = 0; i < clouds; ++i)
    order[i] = i;
  Random rng(seed);
  for (std::size_t i = clouds; i > 1; --i)
    std::swap(order[i - 1], order[rng.next() % i]);
  std::vector<int> fold(clouds, 0);
  for (std::size_t k = 0; k < clouds; ++k)
    fold[order[k]] = static_cast<int>(k % static_cast<std::size_t>(std::max(1, folds)));
  return fold;
}

std::vector<double> meanAucPerCell(const std::vector<TuneCell>& cells,
                                   const std::vector<TuneRow>& rows) {
  std::vector<double> mean(cells.size(), std::nan(""));
  for (std::size_t c = 0; c < cells.size(); ++c) {
    double sum = 0;
    int n = 0;
    for (const auto& r : rows)
      if (r.cell == cells[c]) {
        sum += r.aucPr;
        ++n;
      }
    if (n)
      mean[c] = sum / n;
  }
  return mean;
}

std::ptrdiff_t bestMeanIndex(const std::vector<double>& means) {
  std::ptrdiff_t best = -1;
  for (std::size_t c = 0; c < means.size(); ++c)
    if (!std::isnan(means[c]) && (best < 0 || means[c] > means[static_cast<std::size_t>(best)]))
      best = static_cast<std::ptrdiff_t>(c);
  return best;
}

int tuneFolds(const TuneOptions& options) {
  if (!options.validation.empty())
    return 1;
  return std::min<int>(std::max(2, options.folds), static_cast<int>(options.train.size()));
}

std::vector<TuneHeatmapLayout> tuneHeatmapLayouts(const std::vector<TuneCell>& cells) {
  std::map<std::pair<int, int>, std::vector<std::size_t>> byKernel;  // (kernel, degree)
  for (std::size_t c = 0; c < cells.size(); ++c)
    byKernel[{static_cast<int>(cells[c].kernel),
              cells[c].kernel == Kernel::Poly ? cells[c].degree : 0}]
        .push_back(c);
  std::vector<TuneHeatmapLayout> layouts;
  for (const auto& [key, indices] : byKernel) {
    std::set<double> gammas, Cs;
    for (std::size_t c : indices) {
      gammas.insert(cells[c].gamma);
      Cs.insert(cells[c].C);
    }
    TuneHeatmapLayout l;
    l.kernel = static_cast<Kernel>(key.first);
    l.degree = key.second;
    l.gammas.assign(gammas.begin(), gammas.end());
    l.Cs.assign(Cs.begin(), Cs.end());
    l.cell.assign(l.gammas.size(), std::vector<std::ptrdiff_t>(l.Cs.size(), -1));
    for (std::size_t c : indices) {
      const auto row = std::distance(gammas.begin(), gammas.find(cells[c].gamma));
      const auto col = std::distance(Cs.begin(), Cs.find(cells[c].C));
      auto& slot = l.cell[static_cast<std::size_t>(row)][static_cast<std::size_t>(col)];
      if (slot < 0)  // a repeated cell keeps its first index
        slot = static_cast<std::ptrdiff_t>(c);
    }
    layouts.push_back(std::move(l));
  }
  return layouts;
}

namespace {

std::string rowKey(const TuneCell& c, int fold) {
  char buf[128];
  std::snprintf(buf, sizeof(buf), "%s,%.17g,%.17g,%d,%d", kernelName(c.kernel), c.gamma, c.C,
                c.degree, fold);
  return buf;
}

}  // namespace

std::vector<TuneRow> readTuneCsv(const std::string& csv) {
  std::vector<TuneRow> rows;
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string kernel, field;
    TuneRow r;
    std::getline(ss, kernel, ',');
    auto k = kernelFromName(kernel);
    if (!k.ok())
      continue;
    r.cell.kernel = k.value();
    try {
      std::getline(ss, field, ',');
      r.cell.gamma = std::stod(field);
      std::getline(ss, field, ',');
      r.cell.C = std::stod(field);
      std::getline(ss, field, ',');
      r.cell.degree = std::stoi(field);
      std::getline(ss, field, ',');
      r.fold = std::stoi(field);
      std::getline(ss, field, ',');
      r.aucPr = std::stod(field);
      std::getline(ss, field, ',');
      r.averagePrecision = std::stod(field);
      std::getline(ss, field, ',');
      r.fitSeconds = std::stod(field);
      std::getline(ss, field, ',');
      r.supportVectors = std::stoul(field);
      r.maxSamples = std::getline(ss, field, ',') ? std::stoul(field) : TuneRow::kAnyCap;
    } catch (const std::exception&) {
      continue;  // a damaged row is simply recomputed
    }
    rows.push_back(r);
  }
  return rows;
}

Status writeTuneCsv(const std::string& csv, const std::vector<TuneRow>& rows) {
  return writeFileAtomically(csv, [&](std::ostream& out) -> std::string {
    out << "kernel,gamma,C,degree,fold,auc_pr,average_precision,fit_seconds,support_vectors,"
           "max_samples\n";
    char buf[256];
    for (const auto& r : rows) {
      const int n =
          std::snprintf(buf, sizeof(buf), "%s,%.17g,%.17g,%d,%d,%.17g,%.17g,%.6f,%zu,%zu\n",
                        kernelName(r.cell.kernel), r.cell.gamma, r.cell.C, r.cell.degree, r.fold,
                        r.aucPr, r.averagePrecision, r.fitSeconds, r.supportVectors, r.maxSamples);
      out.write(buf, n);
    }
    return {};
  });
}

namespace {

TrainOptions trainOptionsFor(const TuneCell& c, const TuneOptions& o) {
  TrainOptions t;
  t.svm.kernel = c.kernel;
  t.svm.gamma = c.kernel == Kernel::Linear ? 1.0 : c.gamma;
  t.svm.C = c.C;
  t.svm.degree = c.degree;
  t.svm.balance = o.balance;
  t.standardise = o.standardise;
  t.maxSamples = o.maxSamples;
  t.seed = o.seed;
  t.positiveLabel = o.roles.target;
  t.negativeLabels = o.roles.negatives;
  t.ignoredLabels = o.roles.ignored;
  t.labelNames = o.labelNames;
  return t;
}

}  // namespace

Result<TuneInputs> prepareTuneInputs(const TuneOptions& o, Progress* progress) {
  namespace fs = std::filesystem;
  if (o.cells.empty())
    return Error{"", "the grid is empty", ErrorKind::Invalid};
  if (o.train.empty())
    return Error{"", "no clouds to tune on", ErrorKind::Invalid};
  if (o.validation.empty() && o.train.size() < 2)
    return Error{"", "cross-validation grouped by cloud needs at least 2 clouds",
                 ErrorKind::Invalid};
  TuneInputs in;
  in.folds = tuneFolds(o);
  std::error_code ec;
  fs::create_directories(o.outDir, ec);
  if (ec)
    return Error{o.outDir, "cannot create the output folder: " + ec.message(), ErrorKind::Io};
  const std::string cacheDir = featureCacheDir(o.outDir, o.cacheDir);
  if (Status st = createFeatureCacheDir(cacheDir); !st.ok())
    return st.error();

  // Features, once per cloud (cached on disk).
  in.all = o.train;
  in.all.insert(in.all.end(), o.validation.begin(), o.validation.end());
  in.features.resize(in.all.size());
  for (std::size_t i = 0; i < in.all.size(); ++i) {
    if (isCancelled(progress))
      return Error::cancelled();
    reportProgress(progress, double(i) / double(in.all.size()), "Features " + in.all[i].id);
    bool computed = false;
    ReadOptions read;
    read.schema = o.schema.get();
    auto f = cachedFeatures(in.all[i].path, o.features, o.preprocess, cacheDir, &computed, read);
    if (!f.ok())
      return f.error();
    in.features[i] = std::move(f).value();
    in.featuresComputed += computed ? 1 : 0;
  }
  in.foldOf = groupedFolds(o.train.size(), in.folds, o.seed);
  return in;
}

namespace {

/// The clouds a row fits on (every training cloud outside `fold`, all of them with a fixed
/// validation set) and the ones it is scored on.
struct FoldSplit {
  TrainingSet fit;
  std::vector<std::size_t> validate;
};

FoldSplit foldSplit(const TuneOptions& o, const TuneInputs& in, int fold) {
  const bool fixedValidation = !o.validation.empty();
  FoldSplit split;
  split.fit.dimension = o.features.dimension();
  for (std::size_t i = 0; i < o.train.size(); ++i) {
    const bool inValidation = !fixedValidation && in.foldOf[i] == fold;
    if (inValidation)
      split.validate.push_back(i);
    else
      split.fit.append(in.features[i].features, in.features[i].labels, o.train[i].id, o.roles);
  }
  for (std::size_t i = o.train.size(); i < in.all.size(); ++i)
    split.validate.push_back(i);
  return split;
}

/// The row of a fitted (or failed) cell: the held-out clouds scored with the model.
Result<TuneRow> tuneRowOf(const TuneOptions& o, const TuneInputs& in, const TuneCell& cell,
                          int fold, const FoldSplit& split, const Result<Model>& model) {
  if (!model.ok()) {
    if (model.error().isCancelled())
      return model.error();
    return model.error().rephrased(
        "", std::string(kernelName(cell.kernel)) + " cell: " + model.error().reason);
  }
  TuneRow row;
  row.cell = cell;
  row.fold = fold;
  row.fitClouds = split.fit.clouds;
  for (std::size_t i : split.validate)
    row.validationClouds.push_back(in.all[i].id);
  BatchPredictor predictor(model.value());
  predictor.setThreads(1);
  LabelledScores validation;
  for (std::size_t i : split.validate)
    validation.append(predictor.decision(in.features[i].features), in.features[i].labels, o.roles);
  auto s = summarise(validation);
  if (s.ok()) {
    row.aucPr = s.value().curve.aucPr;
    row.averagePrecision = s.value().curve.averagePrecision;
  }
  row.fitSeconds = model.value().training.seconds;
  row.supportVectors = model.value().supportVectors();
  row.maxSamples = o.maxSamples;
  return row;
}

}  // namespace

Result<TuneRow> computeTuneRow(const TuneOptions& o, const TuneInputs& in, const TuneCell& cell,
                               int fold, Progress* progress) {
  const FoldSplit split = foldSplit(o, in, fold);
  const auto model =
      trainModel(split.fit, o.features, o.preprocess, trainOptionsFor(cell, o), progress);
  return tuneRowOf(o, in, cell, fold, split, model);
}

std::size_t tuneKernelMemory(const TuneOptions& o) {
  if (o.kernelMemory > 0)
    return o.kernelMemory;
  const long pages = sysconf(_SC_PHYS_PAGES), pageSize = sysconf(_SC_PAGE_SIZE);
  const std::size_t physical =
      pages > 0 && pageSize > 0 ? std::size_t(pages) * std::size_t(pageSize) : 0;
  return std::min<std::size_t>(physical / 3, std::size_t(8) << 30);
}

Result<TuneResult> finishTune(const TuneOptions& o, const TuneInputs& in,
                              const std::vector<TuneRow>& rows, Progress* progress,
                              const std::vector<TuneCell>* candidates) {
  // Rows in grid order, so the CSV reads the same however they were computed.
  TuneResult result;
  std::vector<TuneRow> ordered;
  for (const auto& c : o.cells)
    for (int f = 0; f < in.folds; ++f)
      for (const auto& r : rows)
        if (r.cell == c && r.fold == f) {
          ordered.push_back(r);
          if (r.maxSamples == TuneRow::kAnyCap)  // recorded without its cap: this run's
            ordered.back().maxSamples = o.maxSamples;
        }
  result.rows = ordered;
  if (auto st = writeTuneCsv(o.outDir + "/tune.csv", ordered); !st.ok())
    return st.error();

  const std::vector<TuneCell>& pool = candidates ? *candidates : o.cells;
  if (pool.empty())
    return Error{"", "no cell to choose the best from", ErrorKind::Invalid};
  const auto means = meanAucPerCell(pool, ordered);
  const auto best = static_cast<std::size_t>(std::max<std::ptrdiff_t>(0, bestMeanIndex(means)));
  result.best = pool[best];
  result.bestMeanAucPr = means[best];
  double ap = 0;
  int n = 0;
  for (const auto& r : ordered)
    if (r.cell == result.best) {
      ap += r.averagePrecision;
      ++n;
    }
  result.bestMeanAveragePrecision = n ? ap / n : 0;

  reportProgress(progress, 0.92, "Training the best setting on all training clouds");
  TrainingSet everything;
  everything.dimension = o.features.dimension();
  for (std::size_t i = 0; i < o.train.size(); ++i)
    everything.append(in.features[i].features, in.features[i].labels, o.train[i].id, o.roles);
  auto model = trainModel(everything, o.features, o.preprocess, trainOptionsFor(result.best, o));
  if (!model.ok())
    return model.error();
  result.bestModelPath = o.outDir + "/best.model";
  if (auto st = model.value().save(result.bestModelPath); !st.ok())
    return st.error();
  reportProgress(progress, 1.0, "Tuned");
  return result;
}

namespace {

/// Every cell of `o.cells` on every fold, fitted on at most o.maxSamples points: cells that
/// differ only in C share a kernel matrix, groups run side by side. `csv` is rewritten as rows
/// arrive and its rows for this grid and cap are resumed (counted in `resumed`). Progress goes
/// from `from` to `to`.
Result<std::vector<TuneRow>> fitGrid(const TuneOptions& o, const TuneInputs& in,
                                     const std::string& csv, Progress* progress, double from,
                                     double to, const TuneRowCallback& onRow,
                                     std::size_t& resumed) {
  const int folds = in.folds;
  // Resume: rows already in the CSV for this grid and cap are kept (a row of an older file,
  // which did not record its cap, is taken as of this one).
  std::map<std::string, TuneRow> done;
  for (auto r : readTuneCsv(csv))
    if (r.maxSamples == o.maxSamples || r.maxSamples == TuneRow::kAnyCap) {
      r.maxSamples = o.maxSamples;
      done[rowKey(r.cell, r.fold)] = r;
    }
  struct Task {
    std::size_t cell;
    int fold;
  };
  std::vector<Task> tasks;
  std::vector<TuneRow> rows;
  for (std::size_t c = 0; c < o.cells.size(); ++c)
    for (int f = 0; f < folds; ++f) {
      auto it = done.find(rowKey(o.cells[c], f));
      if (it != done.end()) {
        rows.push_back(it->second);
        ++resumed;
      } else {
        tasks.push_back({c, f});
      }
    }

  // Cells that differ only in C share a kernel matrix (trainModelsAlongC): one group per fold,
  // kernel, gamma and degree. Groups run side by side as far as their matrices fit in memory;
  // the rest of the threads fit a group's cells in parallel.
  struct Group {
    int fold;
    std::vector<Task> tasks;
  };
  std::vector<Group> groups;
  for (const Task& t : tasks) {
    const TuneCell& c = o.cells[t.cell];
    auto same = std::find_if(groups.begin(), groups.end(), [&](const Group& g) {
      const TuneCell& first = o.cells[g.tasks.front().cell];
      return g.fold == t.fold && first.kernel == c.kernel && first.gamma == c.gamma &&
             first.degree == c.degree;
    });
    if (same == groups.end())
      groups.push_back({t.fold, {t}});
    else
      same->tasks.push_back(t);
  }
  const int threads = o.threads > 0
                          ? o.threads
                          : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const std::size_t memory = tuneKernelMemory(o);
  std::size_t largest = 0;  // the largest fit's kernel matrix
  for (int f = 0; f < folds; ++f) {
    std::size_t rowsFitted = 0;
    for (std::size_t i = 0; i < o.train.size(); ++i)
      if (!o.validation.empty() || in.foldOf[i] != f)
        for (uint32_t label : in.features[i].labels)
          rowsFitted += o.roles.roleOf(label) != 0;
    const std::size_t n = o.maxSamples == 0 ? rowsFitted : std::min(rowsFitted, o.maxSamples);
    largest = std::max(largest, kernelMatrixBytes(n + 2));
  }
  int side = threads;  // groups at once; with no room for one matrix, cells fit alone anyway
  while (side > 1 && largest <= memory && largest * std::size_t(side) > memory)
    --side;
  SharedKernelOptions shared;
  shared.threads = std::max(1, threads / side);
  shared.memory = memory / std::size_t(side);

  std::mutex mutex;
  std::atomic<std::size_t> next{0}, finished{0};
  std::optional<Error> firstError;
  auto worker = [&] {
    while (true) {
      const std::size_t g = next++;
      if (g >= groups.size() || isCancelled(progress))
        return;
      const Group& group = groups[g];
      const FoldSplit split = foldSplit(o, in, group.fold);
      std::vector<TrainOptions> fits;
      for (const Task& t : group.tasks)
        fits.push_back(trainOptionsFor(o.cells[t.cell], o));
      trainModelsAlongC(
          split.fit, o.features, o.preprocess, fits, shared,
          [&](std::size_t k, Result<Model> model) {
            const TuneCell& cell = o.cells[group.tasks[k].cell];
            auto row = tuneRowOf(o, in, cell, group.fold, split, model);
            if (!row.ok()) {
              std::lock_guard<std::mutex> lock(mutex);
              if (!row.error().isCancelled() && !firstError)
                firstError = row.error();
              return;
            }
            {
              std::lock_guard<std::mutex> lock(mutex);
              rows.push_back(row.value());
              writeTuneCsv(csv, rows);
            }
            if (onRow)
              onRow(row.value());
            const std::size_t n = ++finished;
            reportProgress(
                progress, from + (to - from) * double(n) / double(tasks.size()),
                std::string("Grid ") + std::to_string(n) + "/" + std::to_string(tasks.size()));
          },
          progress);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < side; ++t)
    pool.emplace_back(worker);
  for (auto& t : pool)
    t.join();
  if (firstError)
    return *firstError;
  if (isCancelled(progress)) {
    writeTuneCsv(csv, rows);  // keep the finished cells
    return Error::cancelled();
  }
  return rows;
}

}  // namespace

std::vector<TuneCell> screenedCells(const std::vector<TuneCell>& cells,
                                    const std::vector<TuneRow>& rows, std::size_t keep) {
  if (keep == 0)
    keep = std::max<std::size_t>(3, cells.size() / 8);
  const auto means = meanAucPerCell(cells, rows);
  std::vector<std::size_t> order;
  for (std::size_t c = 0; c < cells.size(); ++c)
    if (!std::isnan(means[c]))
      order.push_back(c);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return means[a] > means[b]; });
  order.resize(std::min(order.size(), keep));
  std::sort(order.begin(), order.end());
  std::vector<TuneCell> kept;
  for (std::size_t c : order)
    kept.push_back(cells[c]);
  return kept;
}

Result<TuneResult> runTune(const TuneOptions& o, Progress* progress, const TuneRowCallback& onRow) {
  SubProgress featureProgress(progress, 0.0, 0.2);
  auto prepared = prepareTuneInputs(o, featureProgress.get());
  if (!prepared.ok())
    return prepared.error();
  const TuneInputs& in = prepared.value();
  const std::string csv = o.outDir + "/tune.csv";
  std::size_t resumed = 0;
  const bool screening =
      o.screenSamples > 0 && (o.maxSamples == 0 || o.screenSamples < o.maxSamples);
  if (!screening) {
    auto rows = fitGrid(o, in, csv, progress, 0.2, 0.9, onRow, resumed);
    if (!rows.ok())
      return rows.error();
    auto result = finishTune(o, in, rows.value(), progress);
    if (result.ok())
      result.value().resumed = resumed;
    return result;
  }
  // Screening: the whole grid on a small sample (its own CSV, resumable), then the cells it
  // keeps on the full one.
  TuneOptions screen = o;
  screen.maxSamples = o.screenSamples;
  screen.screenSamples = 0;
  auto first = fitGrid(screen, in, o.outDir + "/screen.csv", progress, 0.2, 0.45, onRow, resumed);
  if (!first.ok())
    return first.error();
  TuneOptions refit = o;
  refit.cells = screenedCells(o.cells, first.value(), o.screenKeep);
  if (refit.cells.empty())
    return Error{"", "screening kept no cell: no fit of the screening sample gave a score",
                 ErrorKind::Invalid};
  auto second = fitGrid(refit, in, csv, progress, 0.45, 0.9, onRow, resumed);
  if (!second.ok())
    return second.error();
  std::vector<TuneRow> rows = std::move(second).value();
  for (const auto& r : first.value())
    if (std::find(refit.cells.begin(), refit.cells.end(), r.cell) == refit.cells.end())
      rows.push_back(r);
  auto result = finishTune(o, in, rows, progress, &refit.cells);
  if (result.ok()) {
    result.value().resumed = resumed;
    result.value().refitted = refit.cells;
  }
  return result;
}

}  // namespace peduncle::core
