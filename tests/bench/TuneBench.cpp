// The sweep: `peduncle tune`'s grid (runTune: cells that differ only in C share one kernel
// matrix, groups and cells on every core) against the same cells fitted one after another with
// libsvm computing its own kernel (computeTuneRow on one thread, the way the rows were computed
// before), in the same run, on the same features. Both ends write tune.csv and best.model
// (finishTune). The rows must be equal; the benchmark says how many are not.
//
//   peduncle_bench_tune                      # 12 training clouds of the paper preset's 50-50
//                                            # split, generated here; --max-samples 2000
//   peduncle_bench_tune --dataset DIR/manifest.json --split 50-50 --max-samples 15000
//                                            # the figure: the split's 36 clouds
//   options: --clouds N (the first N training clouds, 0: all), --kernels linear,rbf,poly,
//   --gammas LIST and --Cs LIST (a smaller grid than the paper's 16 settings per kernel),
//   --screen N [--screen-keep K]: the sweep screens every cell on N points a fold first and
//   refits the best K (`tune --screen`); then the refitted cells' rows are compared with the
//   reference's, and the best cell with the reference's best
//   peduncle_bench_tune --dataset DIR/manifest.json --split 50-50 --clouds 0 --max-samples 15000
//       --screen 2000                         # the 3x, as measured (one line)
// Wall and CPU seconds are both printed: on a loaded machine the CPU ratio is the steadier one,
// the wall ratio is what both cores buy.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <sstream>
#include <string>
#include <thread>

#include "TestSupport.h"
#include "peduncle/core/eval/Tune.h"
#include "peduncle/core/io/CloudIO.h"
#include "peduncle/core/io/Dataset.h"
#include "peduncle/core/synth/SynthDataset.h"

using namespace peduncle;

namespace {

double secondsSince(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

double cpuSeconds() {
  return double(std::clock()) / CLOCKS_PER_SEC;
}

std::vector<double> numbers(const std::string& list) {
  std::vector<double> v;
  std::stringstream ss(list);
  for (std::string x; std::getline(ss, x, ',');)
    v.push_back(std::stod(x));
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  std::string manifest, split = "50-50", kernels = "linear,rbf,poly";
  std::size_t clouds = 12, maxSamples = 2000, screen = 0, screenKeep = 0;
  std::vector<double> gammas, Cs;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i], value = argv[i + 1];
    if (flag == "--dataset")
      manifest = value;
    else if (flag == "--split")
      split = value;
    else if (flag == "--clouds")
      clouds = std::stoul(value);
    else if (flag == "--max-samples")
      maxSamples = std::stoul(value);
    else if (flag == "--kernels")
      kernels = value;
    else if (flag == "--gammas")
      gammas = numbers(value);
    else if (flag == "--Cs")
      Cs = numbers(value);
    else if (flag == "--screen")
      screen = std::stoul(value);
    else if (flag == "--screen-keep")
      screenKeep = std::stoul(value);
    else {
      std::fprintf(stderr, "unknown option %s\n", flag.c_str());
      return 1;
    }
  }
  test::TempDir dir;
  core::TuneOptions o;
  if (manifest.empty()) {
    const auto preset = core::paperPreset();
    const auto& train = preset.splits.at(split).train;
    for (std::size_t k = 0; k < train.size() && o.train.size() < clouds; ++k)
      for (const auto& c : preset.clouds)
        if (c.id == train[k]) {
          const std::string path = dir.file(c.id + ".ply");
          if (!core::writeCloud(path, core::generatePepperCloud(c.params)).ok())
            return 2;
          o.train.push_back({c.id, path});
        }
  } else {
    auto d = core::loadManifest(manifest);
    if (!d.ok()) {
      std::fprintf(stderr, "%s\n", d.error().message().c_str());
      return 2;
    }
    auto train = d.value().subset(split, "train");
    if (!train.ok())
      return 2;
    for (const auto* c : train.value())
      if (o.train.size() < clouds || clouds == 0)
        o.train.push_back({c->id, c->resolvedPath});
  }
  std::vector<core::Kernel> ks;
  std::stringstream list(kernels);
  for (std::string k; std::getline(list, k, ',');)
    ks.push_back(core::kernelFromName(k).value());
  o.cells =
      gammas.empty() && Cs.empty() ? core::paperGrid(ks) : core::customGrid(ks, gammas, Cs, {});
  o.folds = 3;
  o.maxSamples = maxSamples;
  o.cacheDir = dir.file("cache");
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  std::printf("%zu clouds, %zu cells x %d folds, --max-samples %zu, %u cores\n", o.train.size(),
              o.cells.size(), core::tuneFolds(o), maxSamples, cores);

  // Features once (cached), for both.
  o.outDir = dir.file("reference");
  auto t0 = std::chrono::steady_clock::now();
  auto in = core::prepareTuneInputs(o);
  if (!in.ok()) {
    std::fprintf(stderr, "%s\n", in.error().message().c_str());
    return 2;
  }
  std::printf("features: %.1f s\n", secondsSince(t0));

  // Reference: every cell and fold one after another, libsvm computing its own kernel.
  t0 = std::chrono::steady_clock::now();
  double cpu0 = cpuSeconds();
  std::vector<core::TuneRow> alone;
  std::vector<double> kernelSeconds(4, 0.0);
  for (const auto& cell : o.cells)
    for (int f = 0; f < in.value().folds; ++f) {
      const auto c0 = std::chrono::steady_clock::now();
      auto row = core::computeTuneRow(o, in.value(), cell, f);
      kernelSeconds[static_cast<std::size_t>(cell.kernel)] += secondsSince(c0);
      if (!row.ok()) {
        std::fprintf(stderr, "%s\n", row.error().message().c_str());
        return 2;
      }
      alone.push_back(row.value());
    }
  auto reference = core::finishTune(o, in.value(), alone);
  const double referenceSeconds = secondsSince(t0), referenceCpu = cpuSeconds() - cpu0;
  if (!reference.ok())
    return 2;
  for (core::Kernel k : ks)
    std::printf("reference %-7s %.1f s\n", core::kernelName(k),
                kernelSeconds[static_cast<std::size_t>(k)]);

  // Ours: the sweep as `peduncle tune` runs it.
  o.outDir = dir.file("sweep");
  o.screenSamples = screen;
  o.screenKeep = screenKeep;
  t0 = std::chrono::steady_clock::now();
  cpu0 = cpuSeconds();
  auto swept = core::runTune(o);
  const double sweepSeconds = secondsSince(t0), sweepCpu = cpuSeconds() - cpu0;
  if (!swept.ok()) {
    std::fprintf(stderr, "%s\n", swept.error().message().c_str());
    return 2;
  }
  // Every row (without screening) or every refitted cell's row must be the reference's.
  const auto& refitted = swept.value().refitted;
  std::size_t differing = 0, compared = 0;
  for (std::size_t k = 0; k < alone.size(); ++k) {
    const auto& a = swept.value().rows[k];
    const auto& b = reference.value().rows[k];
    if (!refitted.empty() && std::find(refitted.begin(), refitted.end(), b.cell) == refitted.end())
      continue;
    ++compared;
    differing += !(a.cell == b.cell) || a.fold != b.fold || a.aucPr != b.aucPr ||
                 a.averagePrecision != b.averagePrecision || a.supportVectors != b.supportVectors;
  }
  if (!refitted.empty()) {
    // Where the reference's ranking put the cells screening kept.
    const auto means = core::meanAucPerCell(o.cells, reference.value().rows);
    std::vector<std::size_t> order(o.cells.size());
    for (std::size_t c = 0; c < order.size(); ++c)
      order[c] = c;
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return means[a] > means[b]; });
    std::printf("screening on %zu points kept %zu cells; their ranks in the reference:", screen,
                refitted.size());
    for (const auto& cell : refitted)
      for (std::size_t r = 0; r < order.size(); ++r)
        if (o.cells[order[r]] == cell)
          std::printf(" %zu", r + 1);
    std::printf("\n");
  }
  const auto& best = swept.value().best;
  const bool sameBest = best == reference.value().best;
  std::printf("reference (one after another, 1 thread): %.1f s wall, %.1f s CPU\n",
              referenceSeconds, referenceCpu);
  std::printf("sweep (shared kernels, %u cores%s):        %.1f s wall, %.1f s CPU\n", cores,
              screen ? ", screened" : "", sweepSeconds, sweepCpu);
  std::printf("ratio sweep / reference: wall %.3f (%.2fx faster), CPU %.3f\n",
              sweepSeconds / referenceSeconds, referenceSeconds / sweepSeconds,
              sweepCpu / referenceCpu);
  std::printf("rows differing: %zu of %zu; best cell %s gamma %g C %g, mean AUC %.6f (%s)\n",
              differing, compared, core::kernelName(best.kernel), best.gamma, best.C,
              swept.value().bestMeanAucPr, sameBest ? "the same" : "NOT the same");
  return differing == 0 && sameBest ? 0 : 3;
}
