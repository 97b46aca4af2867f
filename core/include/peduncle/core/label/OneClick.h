#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "peduncle/core/cloud/LabeledCloud.h"

namespace peduncle::core {

/// One-click fruit: what a click on a pepper labels.
struct FruitPickParams {
  float searchRadius = 0.08f;    ///< metres around the click the fruit is fitted in
  float colourDistance = 70.0f;  ///< RGB distance (0..441) from the clicked colour
  float reach = 1.3f;            ///< points up to this many fitted radii from the centre
  float topCut = 0.75f;          ///< ...and below this many radii above it (the calyx sits there)
  float linkRadius = 0.006f;     ///< metres between neighbours of the labelled surface
  Eigen::Vector3f up = Eigen::Vector3f(0, -1, 0);  ///< against gravity (the sensor's -y)
};

struct FruitPick {
  bool found = false;  ///< a sphere explained the clicked surface
  Eigen::Vector3f centre = Eigen::Vector3f::Zero();
  float radius = 0;
  std::vector<uint32_t> points;  ///< sorted
};

/// Fits the fruit body under `seed` (RANSAC sphere, core fitFruitSphere, on the points near
/// the click whose colour is close to the clicked one) and returns its visible surface: the
/// points of that colour within `reach` radii of the centre and below the calyx cut, connected
/// to the click through neighbours `linkRadius` apart. Not found: empty.
FruitPick pickFruit(const LabeledCloud& cloud, uint32_t seed, const FruitPickParams& params = {});

/// One-click peduncle: a click on the stalk grows along it.
struct StalkPickParams {
  float neighbourRadius = 0.005f;  ///< metres between consecutive stalk points
  float shapeRadius = 0.008f;      ///< neighbourhood of a point's shape test
  /// A point continues the stalk when its neighbourhood is elongated: the largest eigenvalue
  /// of its covariance is at least this share of the three (a calyx, a fruit surface or a
  /// thick stem are flatter and stop the growth).
  float minLinearity = 0.6f;
  float colourDistance = 60.0f;  ///< RGB distance from the clicked colour
  float maxLength = 0.08f;       ///< metres from the click at most
};

/// Grows from `seed` along the stalk: neighbours of similar colour whose neighbourhood is
/// elongated, up to `maxLength` from the click; stops where the shape widens (the calyx, the
/// main stem). Returns the points, sorted; the seed alone when it is not on a stalk.
std::vector<uint32_t> pickStalk(const LabeledCloud& cloud, uint32_t seed,
                                const StalkPickParams& params = {});

/// Accept one cluster of a proposal: the points proposed the same class as `seed` that a chain
/// of such points links to it, with steps no longer than `tolerance` metres (0: three times
/// the median spacing of those points, measured on a sample). Sorted; empty when `seed` has no
/// proposal (`proposal[seed]` is 0).
std::vector<uint32_t> proposalCluster(const std::vector<Eigen::Vector3f>& positions,
                                      const std::vector<uint32_t>& proposal, uint32_t seed,
                                      float tolerance = 0.0f);

}  // namespace peduncle::core
