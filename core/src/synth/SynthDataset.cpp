#include "peduncle/core/synth/SynthDataset.h"

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "peduncle/core/base/Random.h"
#include "peduncle/core/io/CloudIO.h"

namespace peduncle::core {

namespace {

SynthCloudSpec cloudSpec(int trip, int index, PepperColour colour, double redFraction) {
  SynthCloudSpec s;
  char id[32];
  std::snprintf(id, sizeof(id), "ft%d_%03d", trip, index);
  s.id = id;
  s.params.seed = static_cast<uint64_t>(1000 * trip + index);
  s.params.colour = colour;
  s.params.redFraction = redFraction;
  s.params.trip = trip;
  s.params.clutter = trip == 1 ? Clutter::Low : Clutter::High;
  return s;
}

/// Splits `ids` by a deterministic shuffle: the first `train` go to train, the next `test` to
/// test.
void assign(std::vector<std::string> ids, std::size_t train, std::size_t test, uint64_t seed,
            DatasetSplit& split) {
  Random rng(seed);
  for (std::size_t i = ids.size(); i > 1; --i)
    std::swap(ids[i - 1], ids[rng.next() % i]);
  for (std::size_t i = 0; i < train + test && i < ids.size(); ++i)
    (i < train ? split.train : split.test).push_back(ids[i]);
}

}  // namespace

SynthDatasetSpec paperPreset() {
  SynthDatasetSpec spec;
  spec.name = "paper";
  std::vector<std::string> t1red, t2red, t2green, t2mixed;
  int index = 1;
  for (int i = 0; i < 28; ++i) {
    spec.clouds.push_back(cloudSpec(1, index++, PepperColour::Red, 1.0));
    t1red.push_back(spec.clouds.back().id);
  }
  index = 1;
  for (int i = 0; i < 33; ++i) {
    spec.clouds.push_back(cloudSpec(2, index++, PepperColour::Red, 1.0));
    t2red.push_back(spec.clouds.back().id);
  }
  for (int i = 0; i < 9; ++i) {
    spec.clouds.push_back(cloudSpec(2, index++, PepperColour::Green, 0.0));
    t2green.push_back(spec.clouds.back().id);
  }
  for (double f : {0.325, 0.75}) {
    spec.clouds.push_back(cloudSpec(2, index++, PepperColour::Mixed, f));
    t2mixed.push_back(spec.clouds.back().id);
  }
  // Table III of the paper.
  DatasetSplit half, most;
  assign(t1red, 14, 14, 11, half);
  assign(t2red, 18, 15, 12, half);
  assign(t2green, 4, 5, 13, half);
  assign(t2mixed, 0, 2, 14, half);
  assign(t1red, 21, 7, 21, most);
  assign(t2red, 29, 4, 22, most);
  assign(t2green, 5, 4, 23, most);
  assign(t2mixed, 2, 0, 24, most);
  spec.splits["50-50"] = half;
  spec.splits["79-21"] = most;
  return spec;
}

SynthDatasetSpec samplePreset() {
  SynthDatasetSpec spec;
  spec.name = "sample";
  const std::pair<PepperColour, double> kinds[] = {
      {PepperColour::Red, 1.0},   {PepperColour::Red, 1.0},     {PepperColour::Green, 0.0},
      {PepperColour::Green, 0.0}, {PepperColour::Mixed, 0.325}, {PepperColour::Mixed, 0.75}};
  DatasetSplit split;
  int index = 1;
  for (const auto& [colour, fraction] : kinds) {
    SynthCloudSpec s = cloudSpec(index <= 2 ? 1 : 2, index, colour, fraction);
    char id[32];
    std::snprintf(id, sizeof(id), "sample_%02d_%s", index, colourName(colour));
    s.id = id;
    s.params.seed = static_cast<uint64_t>(900 + index);
    (index % 2 ? split.train : split.test).push_back(s.id);
    spec.clouds.push_back(s);
    ++index;
  }
  spec.splits["50-50"] = split;
  return spec;
}

SynthDatasetSpec scenesPreset() {
  SynthDatasetSpec spec;
  spec.name = "scenes";
  DatasetSplit split;
  for (int i = 1; i <= 40; ++i) {
    SynthCloudSpec s;
    char id[32];
    std::snprintf(id, sizeof(id), "scene_%03d", i);
    s.id = id;
    s.params.seed = static_cast<uint64_t>(5000 + i);
    s.params.colour = PepperColour::Mixed;
    s.params.redFraction = 0.5;
    s.params.trip = i <= 20 ? 1 : 2;
    s.params.clutter = i <= 20 ? Clutter::Low : Clutter::High;
    s.params.minPeppers = 2;
    s.params.maxPeppers = 6;
    (i % 2 ? split.train : split.test).push_back(s.id);
    spec.clouds.push_back(s);
  }
  spec.splits["50-50"] = split;
  return spec;
}

SynthDatasetSpec customPreset(int count, uint64_t seed, PepperColour colour, Clutter clutter,
                              int trip) {
  SynthDatasetSpec spec;
  spec.name = "generated";
  DatasetSplit split;
  Random rng(seed);
  for (int i = 1; i <= count; ++i) {
    SynthCloudSpec s = cloudSpec(trip, i, colour, colour == PepperColour::Green ? 0.0 : 1.0);
    if (colour == PepperColour::Mixed)
      s.params.redFraction = rng.uniform(0.25, 0.8);
    char id[32];
    std::snprintf(id, sizeof(id), "cloud_%03d", i);
    s.id = id;
    s.params.seed = seed * 100003 + static_cast<uint64_t>(i);
    s.params.clutter = clutter;
    (i % 2 ? split.train : split.test).push_back(s.id);
    spec.clouds.push_back(s);
  }
  spec.splits["50-50"] = split;
  return spec;
}

Result<Dataset> writeSynthDataset(const SynthDatasetSpec& spec, const std::string& folder,
                                  Progress* progress, double cutDistance) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec)
    return Error{folder, "cannot create the folder: " + ec.message(), ErrorKind::Io};
  Dataset d;
  d.name = spec.name;
  d.cutDistance = cutDistance;
  d.manifestPath = (fs::path(folder) / "manifest.json").string();
  d.splits = spec.splits;
  d.clouds.resize(spec.clouds.size());
  std::vector<std::optional<Error>> errors(spec.clouds.size());
  std::atomic<int> done{0};
  const int n = static_cast<int>(spec.clouds.size());
#pragma omp parallel for schedule(dynamic, 1)
  for (int i = 0; i < n; ++i) {
    const auto& s = spec.clouds[static_cast<std::size_t>(i)];
    if (isCancelled(progress))
      continue;
    CloudTruth truth;
    const LabeledCloud cloud = generateCloud(s.params, &truth);
    placeTruthCuts(truth, cutDistance);
    DatasetCloud& c = d.clouds[static_cast<std::size_t>(i)];
    c.id = s.id;
    c.path = s.id + ".ply";
    c.resolvedPath = (fs::path(folder) / c.path).string();
    c.trip = s.params.trip;
    c.colour = colourName(s.params.colour);
    c.truth = s.id + ".truth.json";
    c.resolvedTruth = (fs::path(folder) / c.truth).string();
    c.redFraction = s.params.redFraction;
    c.seed = s.params.seed;
    c.extraJson = std::string("{\"clutter\":\"") + clutterName(s.params.clutter) +
                  "\",\"points\":" + std::to_string(cloud.size()) +
                  ",\"peppers\":" + std::to_string(truth.peppers.size()) + "}";
    if (auto st = writeCloud(c.resolvedPath, cloud); !st.ok())
      errors[static_cast<std::size_t>(i)] = st.error();
    else if (auto tt = writeTruth(c.resolvedTruth, truth); !tt.ok())
      errors[static_cast<std::size_t>(i)] = tt.error();
    const int finished = ++done;
    reportProgress(progress, double(finished) / n, "Generated " + s.id);
  }
  if (isCancelled(progress))
    return Error::cancelled(folder);
  for (const auto& e : errors)
    if (e)
      return *e;
  if (auto st = writeManifest(d.manifestPath, d); !st.ok())
    return st.error();
  return d;
}

}  // namespace peduncle::core
