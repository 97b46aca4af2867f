#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "CliProgress.h"
#include "Commands.h"
#include "peduncle/core/eval/DatasetStats.h"

namespace peduncle::cli {

namespace {

struct StatsOptions {
  std::string dataset;
  bool json = false;
};

int runStats(const StatsOptions& o) {
  auto d = core::loadManifest(o.dataset);
  if (!d.ok())
    return failInput(d.error());
  CliProgress bar(o.json);
  auto s = core::datasetStatistics(d.value(), &bar.progress());
  if (!s.ok())
    return failInput(s.error());
  const auto& st = s.value();
  if (o.json) {
    nlohmann::ordered_json j;
    j["clouds"] = st.clouds;
    j["points_mean"] = st.meanPoints;
    j["points_min"] = st.minPoints;
    j["points_max"] = st.maxPoints;
    j["peduncle_fraction"] = st.peduncleFraction;
    j["hue_bins_degrees"] = 360 / core::kHueBins;
    for (const auto& [k, h] : st.hue)
      j["hue"][k] = std::vector<double>(h.begin(), h.end());
    for (const auto& [k, v] : st.peduncleBodyHueOverlap)
      j["peduncle_body_hue_overlap"][k] = v;
    std::cout << j.dump() << "\n";
    return kExitOk;
  }
  std::printf("%zu clouds, %.0f points per cloud (min %.0f, max %.0f), peduncle %.2f%% of points\n",
              st.clouds, st.meanPoints, st.minPoints, st.maxPoints, 100 * st.peduncleFraction);
  std::printf("\nhue histograms (share of points per 20-degree bin, 0..360):\n");
  for (const auto& [k, h] : st.hue) {
    std::printf("  %-16s", k.c_str());
    for (double v : h)
      std::printf(" %4.0f", 100 * v);
    std::printf("\n");
  }
  std::printf("\npeduncle vs pepper-body hue overlap (histogram intersection, 0..1):\n");
  for (const auto& [k, v] : st.peduncleBodyHueOverlap)
    std::printf("  %-6s %.3f\n", k.c_str(), v);
  return kExitOk;
}

}  // namespace

void addStatsCommand(CLI::App& app, Runner& run) {
  auto opts = std::make_shared<StatsOptions>();
  auto* sub = app.add_subcommand("stats",
                                 "Per-class statistics of a labelled dataset: sizes, "
                                 "peduncle share, hue histograms");
  sub->add_option("--dataset", opts->dataset, "dataset manifest.json")->required();
  sub->add_flag("--json", opts->json, "print one JSON object to stdout");
  sub->callback([&run, opts] { run = [opts] { return runStats(*opts); }; });
}

}  // namespace peduncle::cli
