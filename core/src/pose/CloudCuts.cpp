#include "peduncle/core/pose/CloudCuts.h"

#include <chrono>
#include <limits>

#include "peduncle/core/cloud/LabelSchema.h"
#include "peduncle/core/detector/BatchPredictor.h"

namespace peduncle::core {

Result<CloudCuts> cutPoses(const Model& detector, const Model* fruitModel,
                           const LabeledCloud& cloud, const std::string& name,
                           const CutPoseParams& params, FruitSource source,
                           DetectionSource detections, Progress* progress) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const bool useModel = source == FruitSource::Model || (source == FruitSource::Auto && fruitModel);
  if (useModel && !fruitModel)
    return Error{name, "the fruit is to come from a pepper model, and none was given",
                 ErrorKind::Invalid};
  if (useModel && fruitModel->positiveLabel != params.fruitLabel)
    return Error{name,
                 "the pepper model finds '" + fruitModel->className(fruitModel->positiveLabel) +
                     "', not the fruit class '" + fruitModel->className(params.fruitLabel) +
                     "' (train it with --target " + fruitModel->className(params.fruitLabel) + ")",
                 ErrorKind::Invalid};
  if (useModel && !(fruitModel->preprocess == detector.preprocess))
    return Error{name,
                 "the pepper model was trained with other preprocessing (voxel, outlier "
                 "removal) than the detector; train both with the same",
                 ErrorKind::Invalid};
  SubProgress scoring(progress, 0.0, useModel ? 0.6 : 0.9);
  auto scored = scoreCloud(detector, cloud, name, scoring.get());
  if (!scored.ok())
    return scored.error();
  CloudCuts out;
  out.scored = std::move(scored).value();
  const LabeledCloud& prepared = out.scored.prepared.cloud;
  out.isPepper.assign(prepared.size(), 0);
  if (useModel) {
    out.fruitSource = "model";
    std::vector<float> fruitScores;
    if (fruitModel->features == detector.features) {
      fruitScores = BatchPredictor(*fruitModel).decision(out.scored.prepared.features);
    } else {
      SubProgress fruitProgress(progress, 0.6, 0.9);
      auto fruit = scoreCloud(*fruitModel, cloud, name, fruitProgress.get());
      if (!fruit.ok())
        return fruit.error();
      if (fruit.value().scores.size() != prepared.size())
        return Error{name, "the pepper model's preprocessing gave a different cloud",
                     ErrorKind::Internal};
      fruitScores = std::move(fruit.value().scores);
    }
    for (std::size_t i = 0; i < fruitScores.size(); ++i)
      out.isPepper[i] = fruitScores[i] > 0 ? 1 : 0;
  } else {
    out.fruitSource = "labels";
    std::size_t painted = 0;
    for (std::size_t i = 0; i < prepared.size(); ++i) {
      out.isPepper[i] = prepared.labels()[i] == params.fruitLabel ? 1 : 0;
      painted += out.isPepper[i];
    }
    if (painted == 0)
      return Error{name,
                   "no fruit to work from: the cloud has no points labelled pepper; give a "
                   "pepper model (train one with --target pepper) or paint the peppers",
                   ErrorKind::Invalid};
  }
  if (isCancelled(progress))
    return Error::cancelled(name);
  const auto t1 = Clock::now();
  CutPoseInput input;
  input.positions = &prepared.positions();
  input.isPepper = out.isPepper;
  input.peduncleScores = out.scored.scores;
  if (detections == DetectionSource::Labels)  // above and below every threshold
    for (std::size_t i = 0; i < prepared.size(); ++i)
      input.peduncleScores[i] = prepared.labels()[i] == params.peduncleLabel
                                    ? std::numeric_limits<float>::max()
                                    : std::numeric_limits<float>::lowest();
  input.sensor = prepared.sensorPose();
  SubProgress poses(progress, 0.9, 1.0);
  out.peppers = estimateCutPoses(input, params, poses.get());
  if (isCancelled(progress))
    return Error::cancelled(name);
  const auto t2 = Clock::now();
  out.secondsScoring = std::chrono::duration<double>(t1 - t0).count();
  out.secondsPoses = std::chrono::duration<double>(t2 - t1).count();
  return out;
}

}  // namespace peduncle::core
