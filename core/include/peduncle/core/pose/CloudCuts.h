#pragma once

// The whole cut-pose path for one cloud, shared by `peduncle cutpose`, reproduce and the app:
// preprocess and score with the detector, find the fruit, estimate every pepper's cut.

#include <string>
#include <vector>

#include "peduncle/core/detector/Detector.h"
#include "peduncle/core/detector/Model.h"
#include "peduncle/core/pose/CutPose.h"

namespace peduncle::core {

/// Where the fruit points come from: a pepper model (`train --target pepper`), the cloud's
/// painted pepper labels, or (Auto) the model when there is one, else the labels.
enum class FruitSource { Auto, Labels, Model };

/// Where the peduncle detections come from: the detector's scores (what a robot has), or the
/// cloud's painted peduncle labels (the pose of the ground truth: for checking a truth file or
/// the estimator apart from the detector).
enum class DetectionSource { Model, Labels };

struct CloudCuts {
  ScoredCloud scored;               ///< the detector's view of the cloud
  std::vector<uint8_t> isPepper;    ///< per prepared point
  std::string fruitSource;          ///< "labels" or "model"
  std::vector<PepperPose> peppers;  ///< in the cloud's own coordinates
  double secondsScoring = 0;        ///< read-to-scores (preprocessing, features, SVM)
  double secondsPoses = 0;          ///< scores to poses
};

/// Scores `cloud` with `detector`, takes the fruit from `fruitModel` (may be null) or the
/// labels, and estimates the cuts. A fruit model must share the detector's preprocessing. With
/// no fruit source (Labels or Auto without a model, on a cloud with no pepper labels) the
/// error says what to give.
Result<CloudCuts> cutPoses(const Model& detector, const Model* fruitModel,
                           const LabeledCloud& cloud, const std::string& name,
                           const CutPoseParams& params, FruitSource source = FruitSource::Auto,
                           DetectionSource detections = DetectionSource::Model,
                           Progress* progress = nullptr);

}  // namespace peduncle::core
