#pragma once

#include <cstddef>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "peduncle/core/base/Error.h"
#include "peduncle/core/base/Progress.h"
#include "peduncle/core/detector/Model.h"
#include "peduncle/core/features/FeatureCache.h"
#include "peduncle/core/features/Features.h"
#include "peduncle/core/features/Preprocess.h"

namespace peduncle::core {

/// One setting of the grid.
struct TuneCell {
  Kernel kernel = Kernel::Rbf;
  double gamma = 0.01, C = 100;
  int degree = 3;
  bool operator==(const TuneCell& o) const {
    return kernel == o.kernel && gamma == o.gamma && C == o.C && degree == o.degree;
  }
};

/// The paper's sweep: 16 settings per kernel (gamma 1e-3..1 x C 1..1000 for rbf, poly and
/// sigmoid; 16 values of C from 1e-3 to 1e4 for linear, where gamma plays no part).
std::vector<TuneCell> paperGrid(const std::vector<Kernel>& kernels);
/// libsvm grid.py's ranges: log2 C = -5..15 step 2, log2 gamma = 3..-15 step -2.
std::vector<TuneCell> libsvmGrid(const std::vector<Kernel>& kernels);
/// Explicit lists (any of them may be empty for the defaults of the paper's sweep).
std::vector<TuneCell> customGrid(const std::vector<Kernel>& kernels,
                                 const std::vector<double>& gammas, const std::vector<double>& Cs,
                                 const std::vector<int>& degrees);

struct TuneCloud {
  std::string id, path;
};

struct TuneOptions {
  std::vector<TuneCell> cells;
  int folds = 3;                      ///< grouped by cloud; ignored with a validation set
  std::vector<TuneCloud> train;       ///< the clouds to fit (and cross-validate) on
  std::vector<TuneCloud> validation;  ///< optional fixed validation clouds (no folds then)
  FeatureConfig features;
  PreprocessConfig preprocess;
  bool standardise = false;
  bool balance = false;
  std::size_t maxSamples = 0;  ///< cap on fitting points per cell and fold (stratified)
  /// Screening (successive halving; 0: off, every cell is fitted on maxSamples points): every
  /// cell is first fitted on `screenSamples` points a fold (the same stratified sampling), and
  /// only the `screenKeep` cells of the best mean validation AUC (0: max(3, cells / 8)) are
  /// fitted again on maxSamples, as without screening; the best cell is the best of those.
  /// The other cells' rows are their screening rows (TuneRow::maxSamples says which).
  std::size_t screenSamples = 0;
  std::size_t screenKeep = 0;
  uint32_t seed = 1;
  /// Which class is positive and which are negative or skipped, in fitting and scoring (the
  /// paper's: peduncle against pepper and other plant), and a user schema's class names for
  /// best.model (empty: the paper's).
  ClassRoles roles;
  std::map<uint32_t, std::string> labelNames;
  /// The schema the clouds' ids are checked against (null: the paper's).
  std::shared_ptr<const LabelSchema> schema;
  int threads = 0;  ///< grid cells in parallel (0 = all cores)
  /// Bytes the sweep may hold in kernel matrices shared by the cells that differ only in C
  /// (0: a third of the physical memory, at most 8 GiB); a fit whose matrix does not fit
  /// computes its kernel itself. Either way the rows are the same.
  std::size_t kernelMemory = 0;
  std::string outDir;  ///< tune.csv, heatmap.png, best.model, cache/
  /// Feature cache folder; empty = outDir/cache (featureCacheDir). Lets runs in different
  /// output folders (the app's, one per run) share one cache.
  std::string cacheDir;
};

/// The number of folds runTune uses: 1 with a fixed validation set, else `folds` clamped to
/// [2, number of training clouds].
int tuneFolds(const TuneOptions& options);

struct TuneRow {
  TuneCell cell;
  int fold = 0;
  double aucPr = 0, averagePrecision = 0, fitSeconds = 0;
  std::size_t supportVectors = 0;
  /// The cap on fitting points it was fitted with (TuneOptions::maxSamples, or screenSamples
  /// for a screening row; 0: no cap). kAnyCap for a row of an older tune.csv, which did not
  /// record it.
  std::size_t maxSamples = 0;
  static constexpr std::size_t kAnyCap = ~std::size_t{0};
  /// Cloud ids fitted on and validated on (rows computed in this run; not stored in tune.csv).
  std::vector<std::string> fitClouds, validationClouds;
};

struct TuneResult {
  std::vector<TuneRow> rows;  ///< every cell x fold, finished or resumed
  std::size_t resumed = 0;    ///< rows read back from an earlier tune.csv
  TuneCell best;
  double bestMeanAucPr = 0, bestMeanAveragePrecision = 0;
  /// With screening: the cells fitted again on maxSamples, in grid order (the best is one of
  /// them); empty without.
  std::vector<TuneCell> refitted;
  std::string bestModelPath;
};

/// Folds grouped by cloud: cloud i goes to fold assignment[i]; every fold gets clouds when
/// there are at least `folds` clouds. Deterministic in `seed`.
std::vector<int> groupedFolds(std::size_t clouds, int folds, uint32_t seed);

/// Grid search with grouped K-fold cross-validation (or a fixed validation set). Features are
/// computed once per cloud and configuration and cached in outDir/cache keyed by the file's
/// content hash and the configuration; cells run in parallel; tune.csv is rewritten (atomically)
/// as results arrive, and rerunning into the same folder skips the finished rows. `onRow` (may
/// be empty) is called for each finished row, from worker threads. Writes best.model (the best
/// cell trained on all training clouds).
using TuneRowCallback = std::function<void(const TuneRow&)>;
Result<TuneResult> runTune(const TuneOptions& options, Progress* progress = nullptr,
                           const TuneRowCallback& onRow = {});

/// The steps of runTune, for callers that compute the grid elsewhere (a plan's cells run as
/// separate processes, core/eval/SweepPlan.h): the features of every cloud and the folds,
/// one row (a cell on a fold), and the end (rows in grid order, tune.csv, best.model).
struct TuneInputs {
  std::vector<TuneCloud> all;  ///< training clouds, then the fixed validation clouds
  std::vector<CloudFeatures> features;
  std::vector<int> foldOf;  ///< per training cloud
  int folds = 1;
  std::size_t featuresComputed = 0;  ///< clouds whose features were computed (not cached)
};
/// The bytes of kernel matrices runTune may hold at once (TuneOptions::kernelMemory or its
/// default).
std::size_t tuneKernelMemory(const TuneOptions& options);
/// Checks the options, creates outDir and the cache, reads or computes every cloud's features.
Result<TuneInputs> prepareTuneInputs(const TuneOptions& options, Progress* progress = nullptr);
/// Fits `cell` on every fold but `fold` (all training clouds with a validation set) and scores
/// the held-out clouds. An error names the kernel.
Result<TuneRow> computeTuneRow(const TuneOptions& options, const TuneInputs& inputs,
                               const TuneCell& cell, int fold, Progress* progress = nullptr);
/// Orders `rows` by the grid, writes outDir/tune.csv, picks the best cell (of `candidates`
/// when given, else of the whole grid) and trains it on all training clouds into
/// outDir/best.model.
Result<TuneResult> finishTune(const TuneOptions& options, const TuneInputs& inputs,
                              const std::vector<TuneRow>& rows, Progress* progress = nullptr,
                              const std::vector<TuneCell>* candidates = nullptr);

/// The cells screening keeps: the `keep` (0: max(3, cells / 8)) of the highest mean AUC over
/// `rows`, in grid order (ties: the earlier cell); cells without rows are not kept.
std::vector<TuneCell> screenedCells(const std::vector<TuneCell>& cells,
                                    const std::vector<TuneRow>& rows, std::size_t keep);

/// Mean validation AUC per distinct cell, in the order of `cells`.
std::vector<double> meanAucPerCell(const std::vector<TuneCell>& cells,
                                   const std::vector<TuneRow>& rows);

/// The index of the best mean (the first of the highest; NaN = not computed, skipped), or -1
/// when every mean is NaN. runTune picks its best cell with this.
std::ptrdiff_t bestMeanIndex(const std::vector<double>& means);

/// tune.csv: one line per row (kernel, gamma, C, degree, fold, auc_pr, average_precision,
/// fit_seconds, support_vectors, max_samples), doubles printed to round-trip; written
/// atomically.
Status writeTuneCsv(const std::string& path, const std::vector<TuneRow>& rows);
/// Reads tune.csv; damaged lines are skipped, a missing file gives no rows; a file without the
/// max_samples column gives rows of TuneRow::kAnyCap.
std::vector<TuneRow> readTuneCsv(const std::string& path);

/// How a grid is drawn as heat maps: one per kernel (and poly degree), in the order linear,
/// poly, rbf, sigmoid; rows are the distinct gammas and columns the distinct Cs, both ascending
/// (linear: one row, gamma 0).
struct TuneHeatmapLayout {
  Kernel kernel = Kernel::Rbf;
  int degree = 0;  ///< poly's degree; 0 for the other kernels
  std::vector<double> gammas, Cs;
  std::vector<std::vector<std::ptrdiff_t>> cell;  ///< [row][col]: index into the grid, or -1
};
std::vector<TuneHeatmapLayout> tuneHeatmapLayouts(const std::vector<TuneCell>& cells);

}  // namespace peduncle::core
