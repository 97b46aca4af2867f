#pragma once

// From per-point scores to a cut a robot can act on: the cloud's peppers, each one's peduncle,
// and where to cut it (see docs/CUTPOSE.md for the method and the figures behind its choices).

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "peduncle/core/base/Progress.h"
#include "peduncle/core/cloud/LabeledCloud.h"
#include "peduncle/core/io/TruthFile.h"

namespace peduncle::core {

/// ok: a cut; no_peduncle: the fruit's top is in view but nothing above it was detected;
/// occluded: what lies above the fruit's top is hidden from the sensor (or the fruit is cut by
/// the cloud's edge); ambiguous: detections that do not make one stalk.
enum class CutStatus { Ok, NoPeduncle, Occluded, Ambiguous };
const char* cutStatusName(CutStatus status);

constexpr float kDefaultCutThreshold = -1.4f;

struct CutPoseParams {
  double cutDistance = kDefaultCutDistance;  ///< along the stalk from the fruit top, metres
  /// A point is a peduncle detection when its score is above this. Below the detector's 0: the
  /// thin stalk needs its points found more than it needs them pure (chosen on the scenes
  /// preset's train clouds, see docs/CUTPOSE.md).
  float threshold = kDefaultCutThreshold;
  /// Against gravity in the cloud's frame; zero = the sensor's -y (what a camera held upright
  /// sees as up), from the cloud's sensor pose.
  Eigen::Vector3f up = Eigen::Vector3f::Zero();
  double clusterTolerance = 0.006;   ///< neighbours closer than this join a cluster, metres
  std::size_t minPepperPoints = 60;  ///< smaller pepper clusters are noise
  /// One fruit seen in pieces (a leaf across it): clusters whose fitted bodies' centres are
  /// closer than this times the sum of their radii are one pepper (0 = never merge).
  double fruitMerge = 0.5;
  /// Of the groups of detections that start near the fruit's top, the stalk is the one that
  /// starts nearest among those with at least this share of the largest one's points.
  double nearestShare = 0.4;
  std::size_t minSupport = 6;  ///< detections a stalk needs
  /// A stalk starts on the fruit's top: a group whose first detections lie farther to the side
  /// of the top than this times the fruit's radius runs past the fruit (the main stem, or a
  /// neighbour's stalk) and is not this pepper's (0 = no such check).
  double sideStart = 0.77;
  double maxStalkLength = 0.09;
  /// Two stalk-like groups make a pepper ambiguous unless the second starts this much farther
  /// from the fruit's top than the first.
  double ambiguityGap = 0.006;
  /// The axis comes from the centreline's bands within this of the cut distance.
  double axisWindow = 0.012;
  /// How far inwards (in stalk radii) the cut moves from the centreline of the visible surface,
  /// which lies on the stalk's side facing the sensor.
  double surfaceBias = 0.6;
  /// The classes of the cloud's labels (its schema): the fruit (painted fruit when the fruit
  /// comes from the labels; the class a fruit model must find) and the stalk (painted
  /// detections; the class the detector must find). The paper's pepper (1) and peduncle (2).
  uint32_t fruitLabel = 1;
  uint32_t peduncleLabel = 2;
};

/// One pepper and its cut, in the cloud's own coordinates (metres).
struct PepperPose {
  int id = 0;  ///< 1-based, in order of the fruit's height (highest first)
  CutStatus status = CutStatus::NoPeduncle;
  std::string reason;  ///< why the status is what it is, for people
  Eigen::Vector3f fruitCentre = Eigen::Vector3f::Zero();
  Eigen::Vector3f fruitTop = Eigen::Vector3f::Zero();
  float fruitRadius = 0;
  Eigen::Vector3f cutPoint = Eigen::Vector3f::Zero();
  Eigen::Vector3f axis = Eigen::Vector3f::Zero();      ///< unit, along the stalk from the fruit
  Eigen::Vector3f approach = Eigen::Vector3f::Zero();  ///< unit, from the sensor side, across
  float confidence = 0;                                ///< 0..1
  std::size_t support = 0;                             ///< detections the fit used
  float residual = 0;  ///< rms distance of the detections from the fitted centreline, metres
  std::vector<Eigen::Vector3f> centreline;  ///< the traced stalk, fruit end first
  std::vector<uint32_t> fruitPoints;        ///< indices into the input cloud
  std::vector<uint32_t> peduncleIndices;
};

/// What the estimator works from: positions, which points are fruit (painted, or a pepper
/// model's positive scores) and the peduncle scores (NaN = not scored).
struct CutPoseInput {
  const std::vector<Eigen::Vector3f>* positions = nullptr;
  std::vector<uint8_t> isPepper;
  std::vector<float> peduncleScores;
  SensorPose sensor;
};

/// The sensor's up (its -y axis) in the cloud's frame.
Eigen::Vector3f sensorUp(const SensorPose& sensor);

/// Every pepper of the input and its cut. Never fails: an empty input, no fruit or no
/// detections give no peppers or peppers with a status that says why.
std::vector<PepperPose> estimateCutPoses(const CutPoseInput& input, const CutPoseParams& params,
                                         Progress* progress = nullptr);

}  // namespace peduncle::core
