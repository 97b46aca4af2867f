#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "CliProgress.h"
#include "Commands.h"
#include "peduncle/core/synth/SynthDataset.h"

namespace peduncle::cli {

namespace {

struct GenerateOptions {
  std::string preset, out, colour = "red", clutter = "low", peppers = "1";
  int count = 0, trip = 1;
  double cutDistance = core::kDefaultCutDistance;
  uint64_t seed = 1;
  bool json = false;
};

int runGenerate(const GenerateOptions& o) {
  core::SynthDatasetSpec spec;
  if (!o.preset.empty() && (o.count > 0 || o.peppers != "1")) {
    std::cerr << "peduncle generate: --count and --peppers are for the custom generator; the "
                 "preset '"
              << o.preset << "' fixes its own clouds (leave them out, or leave out --preset)\n";
    return kExitUsage;
  }
  if (o.preset == "paper") {
    spec = core::paperPreset();
  } else if (o.preset == "sample") {
    spec = core::samplePreset();
  } else if (o.preset == "scenes") {
    spec = core::scenesPreset();
  } else {
    if (o.count <= 0) {
      std::cerr << "peduncle generate: give --preset paper|sample|scenes, or --count N (N > 0)\n";
      return kExitUsage;
    }
    const auto colour = o.colour == "green"   ? core::PepperColour::Green
                        : o.colour == "mixed" ? core::PepperColour::Mixed
                                              : core::PepperColour::Red;
    const auto clutter = o.clutter == "none"   ? core::Clutter::None
                         : o.clutter == "high" ? core::Clutter::High
                                               : core::Clutter::Low;
    spec = core::customPreset(o.count, o.seed, colour, clutter, o.trip);
    int lo = 1, hi = 1;
    char dash = 0, extra = 0;
    const int read = std::sscanf(o.peppers.c_str(), "%d%c%d%c", &lo, &dash, &hi, &extra);
    if (read == 1)
      hi = lo;
    if (!(read == 1 || (read == 3 && dash == '-')) || lo < 1 || hi < lo || hi > 12) {
      std::cerr << "peduncle generate: --peppers expects N or MIN-MAX between 1 and 12, got '"
                << o.peppers << "'\n";
      return kExitUsage;
    }
    for (auto& c : spec.clouds) {
      c.params.minPeppers = lo;
      c.params.maxPeppers = hi;
    }
  }
  CliProgress bar(o.json);
  auto d = core::writeSynthDataset(spec, o.out, &bar.progress(), o.cutDistance);
  if (!d.ok())
    return failInput(d.error());
  std::size_t points = 0;
  for (const auto& c : d.value().clouds) {
    const auto extra = nlohmann::json::parse(c.extraJson);
    points += extra.value("points", std::size_t{0});
  }
  if (o.json) {
    nlohmann::ordered_json j;
    j["manifest"] = d.value().manifestPath;
    j["clouds"] = d.value().clouds.size();
    j["points"] = points;
    j["splits"] = d.value().splitNames();
    std::cout << j.dump() << "\n";
  } else {
    std::cout << "wrote " << d.value().clouds.size() << " clouds (" << points << " points) and "
              << d.value().manifestPath << "\n";
  }
  return kExitOk;
}

}  // namespace

void addGenerateCommand(CLI::App& app, Runner& run) {
  auto opts = std::make_shared<GenerateOptions>();
  auto* sub = app.add_subcommand(
      "generate", "Generate synthetic labelled pepper clouds and a manifest (deterministic)");
  sub->add_option("--preset", opts->preset,
                  "paper (72 clouds, the paper's splits), sample (6), or scenes (40 crop-row "
                  "clouds of 2-6 peppers each, for cutpose)")
      ->check(CLI::IsMember({"paper", "sample", "scenes"}));
  sub->add_option("--out", opts->out, "output folder")->required();
  sub->add_option("--count", opts->count, "number of clouds (without --preset)");
  sub->add_option("--seed", opts->seed, "seed (without --preset; default 1)");
  sub->add_option("--colour", opts->colour, "red, green or mixed (default red)")
      ->check(CLI::IsMember({"red", "green", "mixed"}));
  sub->add_option("--clutter", opts->clutter, "none, low or high (default low)")
      ->check(CLI::IsMember({"none", "low", "high"}));
  sub->add_option("--trip", opts->trip, "1, or 2 for the harsher lighting of field trip 2")
      ->check(CLI::Range(1, 2));
  sub->add_option("--peppers", opts->peppers,
                  "peppers per cloud without --preset: N, or MIN-MAX for crop-row scenes "
                  "(default 1)");
  sub->add_option("--cut-distance", opts->cutDistance,
                  "where the truth files place the cut: metres along the stalk from the fruit "
                  "top (default 0.015)")
      ->check(CLI::Range(0.001, 0.2));
  sub->add_flag("--json", opts->json, "print one JSON object to stdout");
  sub->callback([&run, opts] { run = [opts] { return runGenerate(*opts); }; });
}

}  // namespace peduncle::cli
