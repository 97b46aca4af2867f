#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "peduncle/core/cloud/LabelSchema.h"
#include "peduncle/core/cloud/LabeledCloud.h"
#include "peduncle/core/eval/Evaluate.h"

namespace peduncle::core {

/// What the detector did with one point at one threshold, against its label.
enum class Outcome : uint8_t {
  Unlabelled,
  TruePositive,
  FalsePositive,
  FalseNegative,
  TrueNegative
};

/// Per point of `cloud`: the outcome at `threshold` (score >= threshold is predicted target)
/// for the labelled points: `roles.target` is positive, `roles.negatives` negative, as training
/// and evaluation count them (the paper's: peduncle 2 against pepper 1 and other plant 3);
/// label 0, ignored classes and ids outside the roles are Unlabelled.
/// A NaN score is never >= threshold, so it counts as predicted negative (as in confusionAt).
/// Throws std::invalid_argument when scores.size() != cloud.size().
std::vector<Outcome> outcomesAt(const LabeledCloud& cloud, const std::vector<float>& scores,
                                double threshold, const ClassRoles& roles = ClassRoles::paper());

/// Counts of the labelled outcomes; equal to confusionAt() over the labelled points (the
/// LabelledScores that evaluate builds) at the same threshold.
Confusion countOutcomes(const std::vector<Outcome>& outcomes);

/// One spatial group of points with the same outcome.
struct OutcomeCluster {
  std::vector<uint32_t> indices;  ///< point indices into the cloud, sorted
  Eigen::Vector3f centroid = Eigen::Vector3f::Zero();
  Eigen::AlignedBox3f bounds;  ///< of the cluster's points
  double meanScore = 0;
  double maxScore = 0;
};

enum class ClusterOrder { BySize, ByMeanScore };

struct ClusterParams {
  float tolerance = 0.005f;   ///< metres: points closer than this are in the same cluster
  std::size_t minPoints = 5;  ///< smaller clusters are dropped
  std::size_t maxPoints = 0;  ///< 0 = no limit; larger clusters are dropped (PCL's rule)
  ClusterOrder order = ClusterOrder::BySize;
};

/// Euclidean clusters (PCL EuclideanClusterExtraction on a kd-tree) of the points whose outcome
/// is `which` (normally FalsePositive or FalseNegative; any outcome but Unlabelled works).
/// Order: BySize, largest first; ByMeanScore, the most confidently wrong first: mean score
/// descending for FalsePositive (and TruePositive), ascending for FalseNegative (and
/// TrueNegative). Ties go to the cluster with the smaller first index, so the order is
/// deterministic. Points with a non-finite position or score are left out.
/// Throws std::invalid_argument when the sizes of cloud, scores and outcomes differ, when
/// `which` is Unlabelled or when params.tolerance is not positive.
std::vector<OutcomeCluster> clusterOutcomes(const LabeledCloud& cloud,
                                            const std::vector<float>& scores,
                                            const std::vector<Outcome>& outcomes, Outcome which,
                                            const ClusterParams& params = {});

}  // namespace peduncle::core
