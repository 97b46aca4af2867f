#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "peduncle/core/cloud/LabeledCloud.h"

namespace peduncle::core {

enum class PepperColour { Red, Green, Mixed };
enum class Clutter { None, Low, High };
const char* colourName(PepperColour c);
const char* clutterName(Clutter c);

/// What one synthetic cloud looks like. Everything else (sizes, shapes, poses, colours) is
/// drawn from `seed`, so the same parameters give byte-identical clouds.
struct SynthParams {
  uint64_t seed = 1;
  PepperColour colour = PepperColour::Red;
  double redFraction = 1.0;  ///< mixed peppers: share of the body that is red
  Clutter clutter = Clutter::Low;
  int trip = 1;  ///< 2: harsher lighting (stronger sun, highlights, gradient)
};

/// Ground truth of the geometry, for tests: where the calyx sits and where the stalk runs.
struct SynthTruth {
  Eigen::Vector3f fruitCentre, up;  ///< camera coordinates; up = against gravity
  Eigen::Vector3f calyxCentre;
  float calyxRadius = 0;               ///< largest sepal radius
  std::vector<Eigen::Vector3f> stalk;  ///< centreline samples, calyx to stem
  float stalkRadius = 0;
  float fruitHeight = 0, fruitWidth = 0;
  bool flatStalk = false;
};

/// One sweet pepper as a Kinect-Fusion reconstruction of a short scan would look: camera at the
/// origin looking along +z, gravity along +y; pepper (1), peduncle with calyx (2), stem, leaves
/// and neighbouring fruit (3); only surfaces seen from 3-5 viewpoints, depth noise growing with
/// distance, 2-3 mm resampling, outliers and small holes.
LabeledCloud generatePepperCloud(const SynthParams& params, SynthTruth* truth = nullptr);

}  // namespace peduncle::core
