#pragma once

// Exact k-nearest-neighbour distances for the statistical outlier filter (Preprocess.cpp).
// Private to the features module.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace peduncle::core::detail {

/// For every point, the mean distance to its `k` nearest other points, as
/// pcl::StatisticalOutlierRemoval computes it (PCL 1.13): the squared distances in float,
/// x, y, z summed in that order (FLANN's L2_Simple); their square roots in double, summed in
/// ascending order; the mean rounded to float. The set of the k nearest is exact, so the
/// means equal those over PCL's k-d tree to the bit (a tie at the k-th distance changes which
/// point is taken, not the distance). FLANN's own pruning is not exact to the last ulp: it can
/// miss a point within a couple of ulps of the k-th distance that this tree keeps; the tests
/// compare with PCL on real captures and on a lattice full of exact ties.
///
/// A bucket k-d tree of our own (median splits along the widest side of each node's tight
/// box, 32 points a leaf, the coordinates stored leaf by leaf) searched depth first, nearer
/// child first; queries run leaf by leaf, in parallel. Each query's search is bounded by the
/// previous query's k-th distance plus the step between them, the distances within the bound are
/// collected without a branch, and the k smallest are found by counting. On the 640x480 capture
/// (241,407 points, k 50) one thread takes about half the time of the same searches on FLANN, where
/// the sorted-array result set's insertions took a third of it.
///
/// `valid[i]` is 0, and the mean 0, for a point that is not finite or that has fewer than k
/// finite other points.
std::vector<float> meanNeighbourDistances(const std::vector<Eigen::Vector3f>& points, int k,
                                          std::vector<uint8_t>& valid);

}  // namespace peduncle::core::detail
