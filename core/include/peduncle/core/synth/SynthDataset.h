#pragma once

#include <string>
#include <vector>

#include "peduncle/core/io/Dataset.h"
#include "peduncle/core/synth/Synth.h"

namespace peduncle::core {

struct SynthCloudSpec {
  std::string id;
  SynthParams params;
};

struct SynthDatasetSpec {
  std::string name;
  std::vector<SynthCloudSpec> clouds;
  std::map<std::string, DatasetSplit> splits;
};

/// The paper's 72 peppers (Tables I-III): trip 1, 28 red; trip 2 (harsher light, more clutter),
/// 33 red, 9 green, 2 mixed (red fractions 0.325 and 0.75); splits 50-50 and 79-21 with the
/// paper's per-trip and per-colour counts.
SynthDatasetSpec paperPreset();
/// The small committed sample in datasets/sample: 2 red, 2 green, 2 mixed, split "50-50".
SynthDatasetSpec samplePreset();
/// Crop-row scenes for the cut pose: 40 clouds of 2-6 peppers of mixed ripeness on one main
/// stem (trip 1 light and low clutter for the first half, trip 2 and high clutter for the
/// second), split "50-50" (20 train, 20 test, both halves in each).
SynthDatasetSpec scenesPreset();
/// N clouds of one colour and clutter from `seed`, with a 50-50 split (alternating).
SynthDatasetSpec customPreset(int count, uint64_t seed, PepperColour colour, Clutter clutter,
                              int trip);

/// Writes every cloud (binary PLY, x y z rgb label), its cut truth (NAME.truth.json, cut at
/// `cutDistance` along the stalk) and manifest.json into `folder`, the clouds in parallel;
/// byte-identical for the same spec.
Result<Dataset> writeSynthDataset(const SynthDatasetSpec& spec, const std::string& folder,
                                  Progress* progress = nullptr,
                                  double cutDistance = kDefaultCutDistance);

}  // namespace peduncle::core
