// Guards against tuning folds that put one cloud on both sides, a wrong best cell, a feature
// cache that serves stale features, lost rows on cancel or resume.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <mutex>
#include <set>

#include "TestSupport.h"
#include "ToyPepper.h"
#include "peduncle/core/eval/Tune.h"
#include "peduncle/core/io/CloudIO.h"

using namespace peduncle;
using peduncle::test::TempDir;

namespace {

std::size_t cacheFiles(const std::string& dir) {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir + "/cache"))
    ++n;
  return n;
}

class Tuning : public ::testing::Test {
 protected:
  void SetUp() override {
    for (uint32_t s = 1; s <= 4; ++s) {
      const std::string path = dir.file("toy" + std::to_string(s) + ".ply");
      ASSERT_TRUE(core::writeCloud(path, test::toyPepper(s, s == 4)).ok());
      options.train.push_back({"toy" + std::to_string(s), path});
    }
    options.cells =
        core::customGrid({core::Kernel::Rbf, core::Kernel::Linear}, {0.01, 0.1}, {1, 10}, {});
    options.folds = 2;
    options.maxSamples = 1500;
    options.outDir = dir.file("tune");
  }
  TempDir dir;
  core::TuneOptions options;
};

TEST(TuneGrid, PaperAndLibsvmGrids) {
  EXPECT_EQ(core::paperGrid({core::Kernel::Rbf}).size(), 16u);
  EXPECT_EQ(core::paperGrid({core::Kernel::Linear}).size(), 16u);
  EXPECT_EQ(core::paperGrid({core::Kernel::Linear, core::Kernel::Rbf, core::Kernel::Poly}).size(),
            48u);
  bool hasPaperSetting = false;
  for (const auto& c : core::paperGrid({core::Kernel::Rbf}))
    hasPaperSetting = hasPaperSetting || (c.gamma == 0.01 && c.C == 100);
  EXPECT_TRUE(hasPaperSetting);
  EXPECT_EQ(core::libsvmGrid({core::Kernel::Rbf}).size(), 110u);  // 10 gammas x 11 Cs
}

TEST(TuneGrid, GroupedFoldsKeepEachCloudInOneFold) {
  for (std::size_t clouds : {2u, 5u, 36u})
    for (int folds : {2, 3, 5}) {
      const auto f = core::groupedFolds(clouds, folds, 7);
      ASSERT_EQ(f.size(), clouds);
      std::set<int> used(f.begin(), f.end());
      EXPECT_EQ(used.size(), std::min<std::size_t>(clouds, static_cast<std::size_t>(folds)));
      EXPECT_EQ(f, core::groupedFolds(clouds, folds, 7));  // deterministic
    }
}

TEST(TuneGrid, FoldsAreClampedToTheClouds) {
  core::TuneOptions o;
  o.train.resize(5);
  o.folds = 3;
  EXPECT_EQ(core::tuneFolds(o), 3);
  o.folds = 1;
  EXPECT_EQ(core::tuneFolds(o), 2);
  o.folds = 9;
  EXPECT_EQ(core::tuneFolds(o), 5);
  o.validation.resize(1);
  EXPECT_EQ(core::tuneFolds(o), 1);
}

TEST(TuneGrid, BestMeanIsTheFirstHighestAndSkipsUnfinished) {
  const double nan = std::nan("");
  EXPECT_EQ(core::bestMeanIndex({nan, 0.5, 0.7, 0.7, 0.1}), 2);
  EXPECT_EQ(core::bestMeanIndex({0.2, nan}), 0);
  EXPECT_EQ(core::bestMeanIndex({nan, nan}), -1);
  EXPECT_EQ(core::bestMeanIndex({}), -1);
}

TEST(TuneGrid, HeatmapLayoutsGroupByKernelWithSortedAxes) {
  const auto cells = core::customGrid({core::Kernel::Rbf, core::Kernel::Linear, core::Kernel::Poly},
                                      {0.1, 0.01}, {10, 1, 100}, {2, 3});
  const auto layouts = core::tuneHeatmapLayouts(cells);
  ASSERT_EQ(layouts.size(), 4u);  // linear, poly 2, poly 3, rbf
  EXPECT_EQ(layouts[0].kernel, core::Kernel::Linear);
  EXPECT_EQ(layouts[1].kernel, core::Kernel::Poly);
  EXPECT_EQ(layouts[1].degree, 2);
  EXPECT_EQ(layouts[2].degree, 3);
  EXPECT_EQ(layouts[3].kernel, core::Kernel::Rbf);
  EXPECT_EQ(layouts[3].degree, 0);
  EXPECT_EQ(layouts[0].gammas, std::vector<double>({0.0}));
  EXPECT_EQ(layouts[3].gammas, std::vector<double>({0.01, 0.1}));
  EXPECT_EQ(layouts[3].Cs, std::vector<double>({1, 10, 100}));
  std::set<std::ptrdiff_t> seen;
  for (const auto& l : layouts) {
    ASSERT_EQ(l.cell.size(), l.gammas.size());
    for (std::size_t r = 0; r < l.cell.size(); ++r) {
      ASSERT_EQ(l.cell[r].size(), l.Cs.size());
      for (std::size_t c = 0; c < l.Cs.size(); ++c) {
        const std::ptrdiff_t i = l.cell[r][c];
        ASSERT_GE(i, 0);
        const auto& cell = cells[static_cast<std::size_t>(i)];
        EXPECT_EQ(cell.kernel, l.kernel);
        EXPECT_EQ(cell.gamma, l.gammas[r]);
        EXPECT_EQ(cell.C, l.Cs[c]);
        if (l.kernel == core::Kernel::Poly) {
          EXPECT_EQ(cell.degree, l.degree);
        }
        seen.insert(i);
      }
    }
  }
  EXPECT_EQ(seen.size(), cells.size());  // every cell drawn exactly once
}

TEST(TuneGrid, CsvRoundTripsTheRows) {
  TempDir dir;
  std::vector<core::TuneRow> rows(3);
  rows[0].cell = {core::Kernel::Rbf, 0.1 / 3, 1e3 / 7, 3};
  rows[0].aucPr = 2.0 / 3;
  rows[0].averagePrecision = 0.123456789012345678;
  rows[0].fitSeconds = 1.25;
  rows[0].supportVectors = 321;
  rows[0].maxSamples = 15000;
  rows[1].cell = {core::Kernel::Linear, 0.0, 1e-3, 3};
  rows[1].fold = 1;
  rows[2].cell = {core::Kernel::Poly, 1, 10, 4};
  rows[2].fold = 2;
  ASSERT_TRUE(core::writeTuneCsv(dir.file("t.csv"), rows).ok());
  const auto back = core::readTuneCsv(dir.file("t.csv"));
  ASSERT_EQ(back.size(), rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(back[i].cell, rows[i].cell);
    EXPECT_EQ(back[i].fold, rows[i].fold);
    EXPECT_EQ(back[i].aucPr, rows[i].aucPr);  // printed to round-trip exactly
    EXPECT_EQ(back[i].averagePrecision, rows[i].averagePrecision);
    EXPECT_NEAR(back[i].fitSeconds, rows[i].fitSeconds, 1e-6);
    EXPECT_EQ(back[i].supportVectors, rows[i].supportVectors);
    EXPECT_EQ(back[i].maxSamples, rows[i].maxSamples);
  }
  EXPECT_TRUE(core::readTuneCsv(dir.file("missing.csv")).empty());
  // A table of before the max_samples column: its rows are of any cap.
  test::writeBytes(dir.file("old.csv"),
                   "kernel,gamma,C,degree,fold,auc_pr,average_precision,fit_seconds,"
                   "support_vectors\nrbf,0.01,100,3,0,0.5,0.5,1.0,10\n");
  const auto old = core::readTuneCsv(dir.file("old.csv"));
  ASSERT_EQ(old.size(), 1u);
  EXPECT_EQ(old[0].maxSamples, core::TuneRow::kAnyCap);
  EXPECT_EQ(old[0].supportVectors, 10u);
}

TEST_F(Tuning, SharedCacheFolderServesRunsInOtherFolders) {
  options.cells = {{core::Kernel::Linear, 0.0, 1, 3}};
  options.cacheDir = dir.file("shared-cache");
  ASSERT_TRUE(core::runTune(options).ok());
  EXPECT_FALSE(std::filesystem::exists(options.outDir + "/cache"));
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(options.cacheDir))
    ++n;
  EXPECT_EQ(n, 4u);
  options.outDir = dir.file("tune-again");
  ASSERT_TRUE(core::runTune(options).ok());
  n = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(options.cacheDir))
    ++n;
  EXPECT_EQ(n, 4u);  // the second folder reused the entries
}

TEST_F(Tuning, WritesEveryRowAndTheBestModelThenResumes) {
  auto r = core::runTune(options);
  ASSERT_TRUE(r.ok()) << r.error().message();
  EXPECT_EQ(r.value().rows.size(), 6u * 2u);  // 4 rbf + 2 linear cells, 2 folds
  EXPECT_EQ(r.value().resumed, 0u);
  EXPECT_TRUE(std::filesystem::exists(options.outDir + "/best.model"));
  auto best = core::Model::load(options.outDir + "/best.model");
  ASSERT_TRUE(best.ok()) << best.error().message();
  EXPECT_EQ(best.value().params.kernel, r.value().best.kernel);
  EXPECT_EQ(best.value().training.clouds.size(), 4u);
  const std::string csv = test::readBytes(options.outDir + "/tune.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 13);
  // Rerun: everything resumes, nothing is refitted, the table is the same.
  int refits = 0;
  auto again = core::runTune(options, nullptr, [&](const core::TuneRow&) { ++refits; });
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again.value().resumed, 12u);
  EXPECT_EQ(refits, 0);
  EXPECT_EQ(test::readBytes(options.outDir + "/tune.csv"), csv);
  // A grown grid fits only the new cells.
  options.cells.push_back({core::Kernel::Rbf, 1.0, 1, 3});
  auto grown = core::runTune(options, nullptr, [&](const core::TuneRow&) { ++refits; });
  ASSERT_TRUE(grown.ok());
  EXPECT_EQ(refits, 2);
}

TEST_F(Tuning, NoCloudIsBothFittedAndValidatedOn) {
  options.folds = 3;
  std::vector<core::TuneRow> rows;
  std::mutex m;
  auto r = core::runTune(options, nullptr, [&](const core::TuneRow& row) {
    std::lock_guard<std::mutex> lock(m);
    rows.push_back(row);
  });
  ASSERT_TRUE(r.ok()) << r.error().message();
  ASSERT_EQ(rows.size(), 6u * 3u);
  for (const auto& row : rows) {
    std::set<std::string> fit(row.fitClouds.begin(), row.fitClouds.end());
    ASSERT_FALSE(row.validationClouds.empty());
    for (const auto& id : row.validationClouds)
      EXPECT_FALSE(fit.count(id)) << id << " leaked";
    EXPECT_EQ(fit.size() + row.validationClouds.size(), options.train.size());
  }
}

TEST_F(Tuning, FeatureCacheFollowsFileContentAndConfiguration) {
  options.cells = {{core::Kernel::Linear, 0.0, 1, 3}};
  ASSERT_TRUE(core::runTune(options).ok());
  EXPECT_EQ(cacheFiles(options.outDir), 4u);
  ASSERT_TRUE(core::runTune(options).ok());
  EXPECT_EQ(cacheFiles(options.outDir), 4u);  // reused
  // Changing one file's content makes a new entry for it alone.
  ASSERT_TRUE(core::writeCloud(options.train[0].path, test::toyPepper(99)).ok());
  std::filesystem::remove(options.outDir + "/tune.csv");
  ASSERT_TRUE(core::runTune(options).ok());
  EXPECT_EQ(cacheFiles(options.outDir), 5u);
  // Changing the feature configuration makes new entries for all.
  options.features.featureRadius = 0.015;
  std::filesystem::remove(options.outDir + "/tune.csv");
  ASSERT_TRUE(core::runTune(options).ok());
  EXPECT_EQ(cacheFiles(options.outDir), 9u);
}

TEST_F(Tuning, FixedValidationSetUsesOneFold) {
  options.validation = {options.train.back()};
  options.train.pop_back();
  auto r = core::runTune(options);
  ASSERT_TRUE(r.ok()) << r.error().message();
  EXPECT_EQ(r.value().rows.size(), 6u);
  for (const auto& row : r.value().rows)
    EXPECT_EQ(row.fold, 0);
  auto best = core::Model::load(options.outDir + "/best.model").value();
  EXPECT_EQ(best.training.clouds.size(), 3u);  // the validation cloud is not trained on
}

TEST_F(Tuning, CancelKeepsFinishedRowsForTheNextRun) {
  options.threads = 1;
  core::Progress progress;
  int seen = 0;
  auto r = core::runTune(options, &progress, [&](const core::TuneRow&) {
    if (++seen == 3)
      progress.cancel();
  });
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().reason, "cancelled");
  EXPECT_EQ(r.error().kind, core::ErrorKind::Cancelled);
  auto resumed = core::runTune(options);
  ASSERT_TRUE(resumed.ok()) << resumed.error().message();
  EXPECT_EQ(resumed.value().resumed, 3u);
  EXPECT_EQ(resumed.value().rows.size(), 12u);
}

TEST_F(Tuning, CancelledBeforeTheFeaturesIsCancelled) {
  core::Progress cancelled;
  cancelled.cancel();
  auto r = core::runTune(options, &cancelled);
  ASSERT_FALSE(r.ok());
  EXPECT_TRUE(r.error().isCancelled()) << r.error().message();
}

TEST_F(Tuning, BadOptionsAreInvalidAndAMissingCloudIsIo) {
  core::TuneOptions empty = options;
  empty.cells.clear();
  auto r = core::runTune(empty);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().kind, core::ErrorKind::Invalid) << r.error().message();
  core::TuneOptions one = options;
  one.train.resize(1);
  r = core::runTune(one);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().kind, core::ErrorKind::Invalid) << r.error().message();
  core::TuneOptions missing = options;
  missing.train[1].path = dir.file("nope.ply");
  r = core::runTune(missing);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().kind, core::ErrorKind::Io) << r.error().message();
  EXPECT_EQ(r.error().file, missing.train[1].path);
}

}  // namespace

TEST_F(Tuning, SweepRowsAndBestCellAreThoseOfTheCellsOneAfterAnother) {
  // The sweep shares a kernel matrix between the cells that differ only in C; each row must be
  // the one a cell fitted on its own (computeTuneRow, libsvm computing its kernel) gives.
  options.cells = core::customGrid({core::Kernel::Linear, core::Kernel::Rbf, core::Kernel::Poly},
                                   {0.001, 0.01, 0.1}, {1, 10, 100}, {});
  options.folds = 3;
  options.maxSamples = 900;
  auto swept = core::runTune(options);
  ASSERT_TRUE(swept.ok()) << swept.error().message();
  auto in = core::prepareTuneInputs(options);
  ASSERT_TRUE(in.ok());
  std::vector<core::TuneRow> alone;
  for (const auto& cell : options.cells)
    for (int f = 0; f < in.value().folds; ++f) {
      auto row = core::computeTuneRow(options, in.value(), cell, f);
      ASSERT_TRUE(row.ok()) << row.error().message();
      alone.push_back(row.value());
    }
  ASSERT_EQ(swept.value().rows.size(), alone.size());
  std::set<double> distinct;
  for (std::size_t k = 0; k < alone.size(); ++k) {
    const auto& a = swept.value().rows[k];
    const auto& b = alone[k];
    EXPECT_TRUE(a.cell == b.cell);
    EXPECT_EQ(a.fold, b.fold);
    EXPECT_EQ(a.aucPr, b.aucPr) << core::kernelName(b.cell.kernel) << " " << b.cell.gamma << " "
                                << b.cell.C << " fold " << b.fold;
    EXPECT_EQ(a.averagePrecision, b.averagePrecision);
    EXPECT_EQ(a.supportVectors, b.supportVectors);
    distinct.insert(b.aucPr);
  }
  EXPECT_GT(distinct.size(), alone.size() / 4);  // the cells really differ
  const auto means = core::meanAucPerCell(options.cells, alone);
  const auto best = core::bestMeanIndex(means);
  ASSERT_GE(best, 0);
  EXPECT_TRUE(swept.value().best == options.cells[static_cast<std::size_t>(best)]);
  EXPECT_EQ(swept.value().bestMeanAucPr, means[static_cast<std::size_t>(best)]);

  // With no room for a matrix every cell fits alone: the same table again.
  options.kernelMemory = 1;
  options.outDir = dir.file("tune-alone");
  auto unshared = core::runTune(options);
  ASSERT_TRUE(unshared.ok());
  for (std::size_t k = 0; k < alone.size(); ++k)
    EXPECT_EQ(unshared.value().rows[k].aucPr, alone[k].aucPr);
}

TEST_F(Tuning, ScreeningRefitsTheBestScreenedCellsExactlyAndPicksAmongThem) {
  // Every cell on a 200-point sample first; the 4 best again on 900 points, each row the one
  // that cell fitted on its own gives; the best cell is the best of those four, here also the
  // best of the whole grid fitted on 900 points.
  options.cells = core::customGrid({core::Kernel::Linear, core::Kernel::Rbf, core::Kernel::Poly},
                                   {0.001, 0.01, 0.1}, {1, 10, 100}, {});
  options.folds = 3;
  options.maxSamples = 900;
  options.screenSamples = 200;
  options.screenKeep = 4;
  auto swept = core::runTune(options);
  ASSERT_TRUE(swept.ok()) << swept.error().message();
  const auto& refitted = swept.value().refitted;
  ASSERT_EQ(refitted.size(), 4u);

  auto in = core::prepareTuneInputs(options);
  ASSERT_TRUE(in.ok());
  const int folds = in.value().folds;
  core::TuneOptions small = options;
  small.maxSamples = 200;
  std::vector<core::TuneRow> screening, full;
  for (const auto& cell : options.cells)
    for (int f = 0; f < folds; ++f) {
      auto s = core::computeTuneRow(small, in.value(), cell, f);
      auto b = core::computeTuneRow(options, in.value(), cell, f);
      ASSERT_TRUE(s.ok() && b.ok());
      screening.push_back(s.value());
      full.push_back(b.value());
    }
  // The kept cells are the screening's best four.
  const auto expected = core::screenedCells(options.cells, screening, 4);
  EXPECT_TRUE(refitted == expected);
  // Rows: the kept cells' on 900 points, the others' their screening rows, each as alone.
  ASSERT_EQ(swept.value().rows.size(), full.size());
  for (std::size_t k = 0; k < full.size(); ++k) {
    const auto& got = swept.value().rows[k];
    const bool kept = std::find(refitted.begin(), refitted.end(), got.cell) != refitted.end();
    const auto& want = kept ? full[k] : screening[k];
    EXPECT_TRUE(got.cell == want.cell);
    EXPECT_EQ(got.fold, want.fold);
    EXPECT_EQ(got.maxSamples, kept ? 900u : 200u);
    EXPECT_EQ(got.aucPr, want.aucPr) << core::kernelName(got.cell.kernel) << " " << got.cell.gamma
                                     << " " << got.cell.C << " fold " << got.fold;
    EXPECT_EQ(got.supportVectors, want.supportVectors);
  }
  // The best: the best of the four on 900 points, and on this data the grid's best too.
  const auto keptMeans = core::meanAucPerCell(refitted, full);
  const auto best = core::bestMeanIndex(keptMeans);
  ASSERT_GE(best, 0);
  EXPECT_TRUE(swept.value().best == refitted[static_cast<std::size_t>(best)]);
  EXPECT_EQ(swept.value().bestMeanAucPr, keptMeans[static_cast<std::size_t>(best)]);
  const auto allMeans = core::meanAucPerCell(options.cells, full);
  EXPECT_TRUE(swept.value().best ==
              options.cells[static_cast<std::size_t>(core::bestMeanIndex(allMeans))]);
  // tune.csv says which rows are screening rows, and a rerun resumes every row.
  std::size_t screeningRows = 0;
  for (const auto& r : core::readTuneCsv(options.outDir + "/tune.csv"))
    screeningRows += r.maxSamples == 200;
  EXPECT_EQ(screeningRows, (options.cells.size() - 4) * std::size_t(folds));
  const std::string csv = test::readBytes(options.outDir + "/tune.csv");
  int refits = 0;
  auto again = core::runTune(options, nullptr, [&](const core::TuneRow&) { ++refits; });
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(refits, 0);
  EXPECT_TRUE(again.value().best == swept.value().best);
  EXPECT_EQ(test::readBytes(options.outDir + "/tune.csv"), csv);
  // Without screening into the same folder, the screened-out cells are fitted on 900 points.
  options.screenSamples = 0;
  refits = 0;
  auto exhaustive = core::runTune(options, nullptr, [&](const core::TuneRow&) { ++refits; });
  ASSERT_TRUE(exhaustive.ok());
  EXPECT_EQ(refits, int((options.cells.size() - 4) * std::size_t(folds)));
  for (std::size_t k = 0; k < full.size(); ++k)
    EXPECT_EQ(exhaustive.value().rows[k].aucPr, full[k].aucPr);
}
