#pragma once

// A k-d tree of our own for the neighbour searches of the features module (the outlier
// filter's k nearest, the features' shared radius search). Private to the features module.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <limits>
#include <utility>
#include <vector>

#include "peduncle/core/base/Progress.h"

namespace peduncle::core::detail {

/// A bucket k-d tree over points (median splits along the widest side of each node's tight box,
/// at most 32 points a leaf, the coordinates stored leaf by leaf), for exact k-nearest and
/// radius searches whose squared distances are computed as FLANN's L2_Simple computes them
/// (float, x, y, z in that order), so their results equal those of PCL's k-d tree.
class PointTree {
 public:
  struct Node {
    float lo[3];
    float hi[3];
    uint32_t begin = 0;
    uint32_t end = 0;
    uint32_t left = 0;   ///< 0 for a leaf
    uint32_t right = 0;  ///< 0 for a leaf
  };
  static constexpr uint32_t kLeafSize = 32;

  /// The tree over `points[order[k]]` (finite points only). The nodes are laid out in
  /// pre-order (a subtree's nodes follow its root, its left subtree's first), so their places
  /// are known before they are built, and the subtrees of many points are built in parallel.
  PointTree(const std::vector<Eigen::Vector3f>& points, std::vector<uint32_t> order);

  /// For every finite point i of `points`: its `count` smallest squared distances to the finite
  /// points (itself included, in no particular order) and the largest of them, passed to
  /// take(i, best, largest) from the worker threads. The points are queried leaf by leaf, in
  /// parallel, each search bounded by the same thread's previous query (limitAfter). Returns
  /// false without calling `take` when there are fewer than `count` finite points, and false
  /// when `progress` was cancelled (checked between leaves; some points then went untaken).
  static bool nearestOfEach(const std::vector<Eigen::Vector3f>& points, uint32_t count,
                            const std::function<void(uint32_t, std::vector<float>&, float)>& take,
                            Progress* progress = nullptr, const char* what = "");

  /// A squared distance that at least k points lie within from `here`, when the k nearest of
  /// `previous` lie within `reach` of it: (reach + |here - previous|)^2 by the triangle
  /// inequality, widened for rounding; infinity when that does not fit a float.
  static float limitAfter(const Eigen::Vector3d& previous, double reach,
                          const Eigen::Vector3d& here) {
    const double r = reach + (here - previous).norm();
    const double squared = r * r * (1 + 1e-5) + 1e-30;
    return squared < double(std::numeric_limits<float>::max())
               ? static_cast<float>(squared)
               : std::numeric_limits<float>::infinity();
  }

  /// The leaves, left to right.
  std::vector<uint32_t> leaves() const;
  const Node& node(uint32_t n) const { return nodes_[n]; }
  uint32_t pointAt(uint32_t i) const { return order_[i]; }

  /// The `count` smallest squared distances from the tree's point at leaf position `q` to the
  /// tree's points (itself included), in no particular order, into `best` (its size is how many
  /// there are). `limit` is a squared distance that at least `count` points lie within
  /// (infinity if none is known): the search only looks inside it. Returns the largest.
  float nearest(uint32_t q, uint32_t count, float limit, std::vector<float>& best,
                std::vector<std::pair<uint32_t, float>>& stack) const {
    const float qx = x_[q], qy = y_[q], qz = z_[q];
    // Every distance within the limit is kept; when 4x count are, the count-th smallest
    // becomes the limit and the rest are dropped.
    const std::size_t compactAt = 4 * std::size_t{count};
    best.resize(compactAt + kLeafSize);
    std::size_t kept = 0;
    stack.clear();
    stack.emplace_back(0u, 0.0f);
    while (!stack.empty()) {
      const auto [n, bound] = stack.back();
      stack.pop_back();
      // A node is skipped only when even its box lies beyond the limit, with a margin for the
      // box distance's rounding.
      if (bound * (1.0f - 1e-5f) > limit)
        continue;
      const Node& node = nodes_[n];
      if (node.left == 0) {
        float* out = best.data();
        for (uint32_t j = node.begin; j < node.end; ++j) {
          const float dx = qx - x_[j], dy = qy - y_[j], dz = qz - z_[j];
          const float d = dx * dx + dy * dy + dz * dz;  // FLANN's L2_Simple, in its order
          out[kept] = d;  // kept only if within the limit: no branch to mispredict
          kept += d <= limit;
        }
        if (kept >= compactAt) {
          limit = keepSmallest(best.data(), kept, count);
          kept = count;
        }
        continue;
      }
      const float dl = boxDistance(nodes_[node.left], qx, qy, qz);
      const float dr = boxDistance(nodes_[node.right], qx, qy, qz);
      if (dl <= dr) {
        stack.emplace_back(node.right, dr);
        stack.emplace_back(node.left, dl);
      } else {
        stack.emplace_back(node.left, dl);
        stack.emplace_back(node.right, dr);
      }
    }
    if (kept > count) {
      const float largest = keepSmallest(best.data(), kept, count);
      best.resize(count);
      return largest;
    }
    best.resize(kept);
    return *std::max_element(best.begin(), best.end());
  }
  /// The points strictly closer than sqrt(`squaredRadius`) to (qx, qy, qz) as (squared
  /// distance, index into the points) in FLANN's sorted order: by distance, then by index.
  void within(float qx, float qy, float qz, float squaredRadius,
              std::vector<std::pair<float, uint32_t>>& found,
              std::vector<std::pair<uint32_t, float>>& stack) const {
    found.clear();
    if (!std::isfinite(qx) || !std::isfinite(qy) || !std::isfinite(qz))
      return;  // as FLANN: nothing is near a point that is not finite
    stack.clear();
    stack.emplace_back(0u, 0.0f);
    std::size_t kept = 0;
    while (!stack.empty()) {
      const auto [n, bound] = stack.back();
      stack.pop_back();
      if (bound * (1.0f - 1e-5f) >= squaredRadius)  // the margin covers the box's rounding
        continue;
      const Node& node = nodes_[n];
      if (node.left == 0) {
        found.resize(kept + (node.end - node.begin));
        for (uint32_t j = node.begin; j < node.end; ++j) {
          const float dx = qx - x_[j], dy = qy - y_[j], dz = qz - z_[j];
          const float d = dx * dx + dy * dy + dz * dz;
          found[kept] = {d, order_[j]};
          kept += d < squaredRadius;  // FLANN's RadiusResultSet: strictly inside; no branch
        }
        continue;
      }
      stack.emplace_back(node.left, boxDistance(nodes_[node.left], qx, qy, qz));
      stack.emplace_back(node.right, boxDistance(nodes_[node.right], qx, qy, qz));
    }
    found.resize(kept);
    std::sort(found.begin(), found.end());  // (distance, index): FLANN's DistanceIndex order
  }
  float x(uint32_t i) const { return x_[i]; }
  float y(uint32_t i) const { return y_[i]; }
  float z(uint32_t i) const { return z_[i]; }

 private:
  static uint32_t nodeCount(uint32_t size);
  /// Builds the subtree of node `index` over order_[begin, end).
  void build(uint32_t index, uint32_t begin, uint32_t end);

  /// Moves the `count` smallest of the `size` non-negative values `v` to its front and returns
  /// the largest of them. The bits of a non-negative float order as the float does, so a
  /// search over them counts its way towards the count-th smallest value (branch-free passes
  /// over a few hundred values, where a quickselect mispredicts half its comparisons),
  /// interpolating and bisecting in turn, until few values are left to sort.
  static float keepSmallest(float* v, std::size_t size, uint32_t count) {
    std::vector<int32_t>& bits = scratch();
    bits.resize(size);
    int32_t hi = 0;
    for (std::size_t i = 0; i < size; ++i) {
      std::memcpy(&bits[i], &v[i], sizeof(float));
      hi = std::max(hi, bits[i]);
    }
    // Invariant: fewer than `count` values are <= lo, at least `count` are <= hi.
    int32_t lo = -1;
    int64_t atMostLo = 0, atMostHi = static_cast<int64_t>(size);
    for (int step = 0; atMostHi - atMostLo > 8 && hi - lo > 1; ++step) {
      int64_t mid = lo + (int64_t(hi) - lo) / 2;
      if (step % 2 == 0)
        mid = std::clamp<int64_t>(
            lo + (int64_t(hi) - lo) * (count - atMostLo) / (atMostHi - atMostLo), lo + 1, hi - 1);
      const auto m = static_cast<int32_t>(mid);
      int64_t atMost = 0;
      for (std::size_t i = 0; i < size; ++i)
        atMost += bits[i] <= m;
      if (atMost >= count) {
        hi = m;
        atMostHi = atMost;
      } else {
        lo = m;
        atMostLo = atMost;
      }
    }
    int32_t threshold = hi;
    if (hi - lo > 1) {  // the few values in (lo, hi]: the count-th smallest is among them
      int32_t between[9];
      int n = 0;
      for (std::size_t i = 0; i < size; ++i) {
        between[n] = bits[i];
        n += bits[i] > lo && bits[i] <= hi;
      }
      for (int i = 1; i < n; ++i)  // an insertion sort of at most 8
        for (int j = i; j > 0 && between[j - 1] > between[j]; --j)
          std::swap(between[j - 1], between[j]);
      threshold = between[count - atMostLo - 1];
    }
    std::size_t below = 0;
    for (std::size_t i = 0; i < size; ++i) {
      v[below] = v[i];
      below += bits[i] < threshold;
    }
    float largest;
    std::memcpy(&largest, &threshold, sizeof(float));
    for (std::size_t i = below; i < count; ++i)
      v[i] = largest;
    return largest;
  }
  static std::vector<int32_t>& scratch() {
    thread_local std::vector<int32_t> bits;
    return bits;
  }
  static float boxDistance(const Node& n, float x, float y, float z) {
    const float dx = std::max(std::max(n.lo[0] - x, x - n.hi[0]), 0.0f);
    const float dy = std::max(std::max(n.lo[1] - y, y - n.hi[1]), 0.0f);
    const float dz = std::max(std::max(n.lo[2] - z, z - n.hi[2]), 0.0f);
    return dx * dx + dy * dy + dz * dz;
  }

  std::vector<uint32_t> order_;
  const std::vector<Eigen::Vector3f>* points_;  ///< while building
  std::vector<Node> nodes_;
  std::vector<float> x_, y_, z_;
};

}  // namespace peduncle::core::detail
