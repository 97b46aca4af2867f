// Reads a cloud, scores it with a model through the model's own preprocessing and features, and
// prints the precision-recall summary of its labelled points (what `peduncle evaluate` prints).
#include <cstdio>
#include <iostream>

#include <peduncle/core/detector/Detector.h>
#include <peduncle/core/eval/Evaluate.h>
#include <peduncle/core/io/CloudIO.h>

namespace core = peduncle::core;

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: consumer MODEL CLOUD\n";
    return 1;
  }
  auto model = core::Model::load(argv[1]);
  if (!model.ok()) {
    std::cerr << model.error().message() << "\n";
    return 2;
  }
  auto cloud = core::readCloud(argv[2]);
  if (!cloud.ok()) {
    std::cerr << cloud.error().message() << "\n";
    return 2;
  }
  auto scored = core::scoreCloud(model.value(), cloud.value().cloud, argv[2]);
  if (!scored.ok()) {
    std::cerr << scored.error().message() << "\n";
    return 2;
  }
  core::LabelledScores labelled;
  labelled.append(scored.value().scores, scored.value().prepared.cloud.labels(),
                  model.value().positiveLabel);
  auto summary = core::summarise(labelled);
  if (!summary.ok()) {
    std::cerr << argv[2] << ": " << summary.error().reason << "\n";
    return 2;
  }
  const auto& s = summary.value();
  std::printf(
      "{\"auc_pr\": %.17g, \"average_precision\": %.17g, \"points\": %zu, \"positives\": %zu}\n",
      s.curve.aucPr, s.curve.averagePrecision, s.points, s.positives);
  return 0;
}
