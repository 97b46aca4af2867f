#pragma once

// A tiny stand-in for the paper preset: 8 small clouds over both trips and all three colours,
// with the paper's two split names, for tests that run the whole set of experiments.

#include <cstdint>
#include <string>
#include <utility>

#include "peduncle/core/synth/SynthDataset.h"

namespace peduncle::test {

inline core::SynthDatasetSpec tinyPaperDataset(uint64_t firstSeed, core::Clutter clutter) {
  core::SynthDatasetSpec spec;
  spec.name = "tiny";
  const std::pair<core::PepperColour, int> kinds[] = {
      {core::PepperColour::Red, 1},   {core::PepperColour::Red, 1},
      {core::PepperColour::Red, 2},   {core::PepperColour::Red, 2},
      {core::PepperColour::Green, 2}, {core::PepperColour::Green, 2},
      {core::PepperColour::Mixed, 2}, {core::PepperColour::Mixed, 2}};
  int i = 0;
  for (const auto& [colour, trip] : kinds) {
    core::SynthCloudSpec c;
    c.id = "c" + std::to_string(i);
    c.params.seed = firstSeed + static_cast<uint64_t>(i);
    c.params.colour = colour;
    c.params.redFraction = colour == core::PepperColour::Mixed ? 0.5
                           : colour == core::PepperColour::Red ? 1
                                                               : 0;
    c.params.clutter = clutter;
    c.params.trip = trip;
    spec.clouds.push_back(c);
    ++i;
  }
  spec.splits["50-50"] = {{"c0", "c2", "c4", "c6"}, {"c1", "c3", "c5", "c7"}};
  spec.splits["79-21"] = {{"c0", "c1", "c2", "c4", "c6", "c7"}, {"c3", "c5"}};
  return spec;
}

}  // namespace peduncle::test
