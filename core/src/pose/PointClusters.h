#pragma once

// Euclidean (single-linkage) clustering of a subset of a cloud's points on a uniform grid.
// Private to the pose module.

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

namespace peduncle::core {

/// How euclideanClusters orders its clusters.
enum class ClusterOrder {
  LargestFirst,  ///< by size, descending (ties: lowest first index)
  ByFirstPoint,  ///< by their lowest index
};

/// The Euclidean clusters of the points `all[indices[i]]`: two points are in one cluster when a
/// chain of points links them with steps no longer than `tolerance` (what PCL's
/// EuclideanClusterExtraction finds). Clusters of fewer than `minSize` points are dropped; the
/// rest come in `order`, each as ascending indices into `all`.
///
/// Union-find over the linked pairs, found on a grid of cells one tolerance wide (a point is
/// only compared with the points of its own and its 13 forward neighbour cells; the cells
/// sorted by their coordinates, their points contiguous). Falls back to region growing over a
/// kd-tree when the points span more than 2^20 cells along an axis.
std::vector<std::vector<uint32_t>> euclideanClusters(
    const std::vector<Eigen::Vector3f>& all, const std::vector<uint32_t>& indices, float tolerance,
    std::size_t minSize, ClusterOrder order = ClusterOrder::LargestFirst);

/// The same clusters by region growing over a PCL kd-tree (one radius search per point): the
/// reference the grid version is tested and benchmarked against.
std::vector<std::vector<uint32_t>> euclideanClustersKdTree(const std::vector<Eigen::Vector3f>& all,
                                                           const std::vector<uint32_t>& indices,
                                                           float tolerance, std::size_t minSize);

/// The points `all[indices[k]]` as a PCL cloud, in that order.
pcl::PointCloud<pcl::PointXYZ>::Ptr toPcl(const std::vector<Eigen::Vector3f>& all,
                                          const std::vector<uint32_t>& indices);

/// Which points of a subset lie within a tolerance of each other, as adjacency lists over the
/// subset's positions k = 0..n-1: the neighbours of k are next[start[k]..start[k+1]) (never k
/// itself), at the distances in `length`.
struct NeighbourGraph {
  std::vector<uint32_t> start;  ///< n + 1 offsets
  std::vector<uint32_t> next;
  std::vector<float> length;
};

/// The neighbour graph of `all[indices[k]]` at `tolerance` (the pairs euclideanClusters links),
/// found on the same grid (a kd-tree when the points span too many cells).
NeighbourGraph neighbourGraph(const std::vector<Eigen::Vector3f>& all,
                              const std::vector<uint32_t>& indices, float tolerance);

/// The points `all[indices[k]]` on a grid of cells one radius wide, for what lies within that
/// radius of a query point (any number of queries, from any thread).
class PointsNear {
 public:
  PointsNear(const std::vector<Eigen::Vector3f>& all, const std::vector<uint32_t>& indices,
             float radius);
  ~PointsNear();
  PointsNear(PointsNear&&) noexcept;
  PointsNear& operator=(PointsNear&&) noexcept;
  /// The positions k of the points strictly closer than the radius to `q`, ascending.
  std::vector<uint32_t> within(const Eigen::Vector3f& q) const;

 private:
  struct Grid;
  std::unique_ptr<Grid> grid_;
  const std::vector<Eigen::Vector3f>* all_;
  const std::vector<uint32_t>* indices_;
  float radius_;
};

}  // namespace peduncle::core
