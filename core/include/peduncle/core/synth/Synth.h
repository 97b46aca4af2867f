#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "peduncle/core/cloud/LabeledCloud.h"
#include "peduncle/core/io/TruthFile.h"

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
  /// More than one: a crop-row scene (generateSceneCloud) with this many peppers, drawn
  /// between minPeppers and maxPeppers; `colour` Mixed then means mixed ripeness (each pepper
  /// red, green or mixed).
  int minPeppers = 1, maxPeppers = 1;
  bool isScene() const { return maxPeppers > 1; }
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
/// `cutTruth`, when given, receives the cut's truth (one pepper, cut at kDefaultCutDistance).
LabeledCloud generatePepperCloud(const SynthParams& params, SynthTruth* truth = nullptr,
                                 CloudTruth* cutTruth = nullptr);

/// What a harvesting robot's camera sees in a crop row, 0.45-0.65 m ahead: one main stem,
/// minPeppers-maxPeppers peppers hanging from it on their stalks at different heights and
/// sides (some behind the stem), leaves around it and some in front of fruit and stalks, so
/// that some peduncles are partly or fully hidden. Scanned and fused as generatePepperCloud.
/// `truth`, when given, receives every pepper's truth (cut at kDefaultCutDistance).
LabeledCloud generateSceneCloud(const SynthParams& params, CloudTruth* truth = nullptr);

/// Either generator, as `params.isScene()` says; `truth` receives the cut's truth.
LabeledCloud generateCloud(const SynthParams& params, CloudTruth* truth = nullptr);

/// The cut's truth of a one-pepper cloud.
CloudTruth cutTruthOf(const SynthTruth& truth, const std::string& colour, float peduncleVisible,
                      float fruitVisible);

}  // namespace peduncle::core
