#include "features/NeighbourDistances.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace peduncle::core::detail {

namespace {

constexpr uint32_t kLeafSize = 32;

struct Node {
  float lo[3];
  float hi[3];
  uint32_t begin = 0;
  uint32_t end = 0;
  uint32_t left = 0;  ///< children left and left + 1; 0 for a leaf
};

/// The k-d tree over the finite points, their coordinates in leaf order.
class Tree {
 public:
  Tree(const std::vector<Eigen::Vector3f>& points, std::vector<uint32_t> order)
      : order_(std::move(order)) {
    nodes_.reserve(2 * (order_.size() / kLeafSize + 1));
    nodes_.push_back(Node{});
    nodes_[0].end = static_cast<uint32_t>(order_.size());
    std::vector<uint32_t> pending{0};
    while (!pending.empty()) {
      const uint32_t n = pending.back();
      pending.pop_back();
      Node node = nodes_[n];
      for (int d = 0; d < 3; ++d) {
        node.lo[d] = std::numeric_limits<float>::infinity();
        node.hi[d] = -std::numeric_limits<float>::infinity();
      }
      for (uint32_t i = node.begin; i < node.end; ++i)
        for (int d = 0; d < 3; ++d) {
          node.lo[d] = std::min(node.lo[d], points[order_[i]][d]);
          node.hi[d] = std::max(node.hi[d], points[order_[i]][d]);
        }
      if (node.end - node.begin > kLeafSize) {
        int axis = 0;
        for (int d = 1; d < 3; ++d)
          if (node.hi[d] - node.lo[d] > node.hi[axis] - node.lo[axis])
            axis = d;
        const uint32_t mid = node.begin + (node.end - node.begin) / 2;
        std::nth_element(order_.begin() + node.begin, order_.begin() + mid,
                         order_.begin() + node.end, [&](uint32_t a, uint32_t b) {
                           const float pa = points[a][axis], pb = points[b][axis];
                           return pa < pb || (pa == pb && a < b);
                         });
        node.left = static_cast<uint32_t>(nodes_.size());
        Node left, right;
        left.begin = node.begin;
        left.end = mid;
        right.begin = mid;
        right.end = node.end;
        nodes_.push_back(left);
        nodes_.push_back(right);
        pending.push_back(node.left);
        pending.push_back(node.left + 1);
      }
      nodes_[n] = node;
    }
    x_.resize(order_.size());
    y_.resize(order_.size());
    z_.resize(order_.size());
    for (std::size_t i = 0; i < order_.size(); ++i) {
      x_[i] = points[order_[i]].x();
      y_[i] = points[order_[i]].y();
      z_[i] = points[order_[i]].z();
    }
  }

  std::vector<uint32_t> leaves() const {
    std::vector<uint32_t> out;
    for (uint32_t n = 0; n < nodes_.size(); ++n)
      if (nodes_[n].left == 0)
        out.push_back(n);
    return out;
  }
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
      const float dr = boxDistance(nodes_[node.left + 1], qx, qy, qz);
      if (dl <= dr) {
        stack.emplace_back(node.left + 1, dr);
        stack.emplace_back(node.left, dl);
      } else {
        stack.emplace_back(node.left, dl);
        stack.emplace_back(node.left + 1, dr);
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
  float x(uint32_t i) const { return x_[i]; }
  float y(uint32_t i) const { return y_[i]; }
  float z(uint32_t i) const { return z_[i]; }

 private:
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
  std::vector<Node> nodes_;
  std::vector<float> x_, y_, z_;
};

/// The mean of the square roots of `squared` (k + 1 values, one of them the point itself at 0)
/// over k, as PCL sums them: in double, in ascending order, the mean rounded to float. The sum
/// is taken in the order given first; it can differ from the ascending one by at most
/// 2 gamma_k times itself (recursive summation of positive terms), and only when the mean lies
/// that close to a point halfway between two floats can the rounding differ: then the values
/// are sorted and summed again.
float meanOfSquareRoots(std::vector<float>& squared, int k) {
  double sum = 0;
  for (float d : squared)
    sum += std::sqrt(double(d));
  const double mean = sum / k;
  const auto rounded = static_cast<float>(mean);
  const double slack = 4.0 * (k + 2) * std::numeric_limits<double>::epsilon() * mean;
  const double below = 0.5 * (double(rounded) + double(std::nextafter(rounded, 0.0f)));
  const double above =
      0.5 * (double(rounded) + double(std::nextafter(rounded, std::numeric_limits<float>::max())));
  if (std::abs(mean - below) > slack && std::abs(above - mean) > slack)
    return rounded;
  std::sort(squared.begin(), squared.end());
  sum = 0;
  for (std::size_t j = 1; j < squared.size(); ++j)
    sum += std::sqrt(double(squared[j]));
  return static_cast<float>(sum / k);
}

}  // namespace

std::vector<float> meanNeighbourDistances(const std::vector<Eigen::Vector3f>& points, int k,
                                          std::vector<uint8_t>& valid) {
  std::vector<float> means(points.size(), 0.0f);
  valid.assign(points.size(), 0);
  std::vector<uint32_t> finite;
  finite.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    if (points[i].allFinite())
      finite.push_back(static_cast<uint32_t>(i));
  if (k < 1 || finite.size() <= static_cast<std::size_t>(k))
    return means;
  const Tree tree(points, std::move(finite));
  const std::vector<uint32_t> leaves = tree.leaves();
  const auto count = static_cast<uint32_t>(k) + 1;  // the point itself comes first, at 0
  const auto leafCount = static_cast<std::ptrdiff_t>(leaves.size());
#pragma omp parallel
  {
    std::vector<float> best;
    std::vector<std::pair<uint32_t, float>> stack;
    best.reserve(8 * std::size_t{count});
    // The previous query of this thread: the `count` points within `reach` of it lie within
    // reach + |q - previous| of the next query q (the triangle inequality), which bounds q's
    // search; the factor covers the rounding of that sum.
    bool havePrevious = false;
    Eigen::Vector3d previous;
    double reach = 0;
#pragma omp for schedule(dynamic, 16)
    for (std::ptrdiff_t l = 0; l < leafCount; ++l) {
      const Node& leaf = tree.node(leaves[static_cast<std::size_t>(l)]);
      for (uint32_t q = leaf.begin; q < leaf.end; ++q) {
        const Eigen::Vector3d here(tree.x(q), tree.y(q), tree.z(q));
        float limit = std::numeric_limits<float>::infinity();
        if (havePrevious) {
          const double r = reach + (here - previous).norm();
          limit = static_cast<float>(r * r * (1 + 1e-5) + 1e-30);
        }
        const float largest = tree.nearest(q, count, limit, best, stack);
        const uint32_t i = tree.pointAt(q);
        means[i] = meanOfSquareRoots(best, k);
        valid[i] = 1;
        previous = here;
        reach = std::sqrt(double(largest));
        havePrevious = true;
      }
    }
  }
  return means;
}

}  // namespace peduncle::core::detail
