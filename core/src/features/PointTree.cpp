#include "features/PointTree.h"

#include <omp.h>

#include <atomic>

// The tree's construction, in a translation unit of its own: it runs OpenMP, which the header
// must not (a file that includes it without -fopenmp would see another class).

namespace peduncle::core::detail {

PointTree::PointTree(const std::vector<Eigen::Vector3f>& points, std::vector<uint32_t> order)
    : order_(std::move(order)), points_(&points) {
  const auto n = static_cast<uint32_t>(order_.size());
  nodes_.resize(nodeCount(n));
#pragma omp parallel
#pragma omp single
  build(0, 0, n);
  x_.resize(n);
  y_.resize(n);
  z_.resize(n);
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t i = 0; i < static_cast<std::ptrdiff_t>(n); ++i) {
    const Eigen::Vector3f& p = points[order_[static_cast<std::size_t>(i)]];
    x_[static_cast<std::size_t>(i)] = p.x();
    y_[static_cast<std::size_t>(i)] = p.y();
    z_[static_cast<std::size_t>(i)] = p.z();
  }
  points_ = nullptr;
}

std::vector<uint32_t> PointTree::leaves() const {
  std::vector<uint32_t> out;
  for (uint32_t n = 0; n < nodes_.size(); ++n)
    if (nodes_[n].left == 0)
      out.push_back(n);
  return out;
}

bool PointTree::nearestOfEach(const std::vector<Eigen::Vector3f>& points, uint32_t count,
                              const std::function<void(uint32_t, std::vector<float>&, float)>& take,
                              Progress* progress, const char* what) {
  std::vector<uint32_t> finite;
  finite.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    if (points[i].allFinite())
      finite.push_back(static_cast<uint32_t>(i));
  if (count == 0 || finite.size() < count)
    return false;
  const PointTree tree(points, std::move(finite));
  const std::vector<uint32_t> leaves = tree.leaves();
  const auto leafCount = static_cast<std::ptrdiff_t>(leaves.size());
  std::atomic<bool> stop{false};
  std::atomic<std::size_t> done{0};
#pragma omp parallel
  {
    std::vector<float> best;
    std::vector<std::pair<uint32_t, float>> stack;
    best.reserve(8 * std::size_t{count});
    // The previous query of this thread: the `count` points within `reach` of it bound the
    // next query's search (limitAfter).
    bool havePrevious = false;
    Eigen::Vector3d previous;
    double reach = 0;
    std::size_t mine = 0;
#pragma omp for schedule(dynamic, 16)
    for (std::ptrdiff_t l = 0; l < leafCount; ++l) {
      if (stop.load(std::memory_order_relaxed))
        continue;
      const Node& leaf = tree.node(leaves[static_cast<std::size_t>(l)]);
      for (uint32_t q = leaf.begin; q < leaf.end; ++q) {
        const Eigen::Vector3d here(tree.x(q), tree.y(q), tree.z(q));
        const float limit = havePrevious ? limitAfter(previous, reach, here)
                                         : std::numeric_limits<float>::infinity();
        const float largest = tree.nearest(q, count, limit, best, stack);
        take(tree.pointAt(q), best, largest);
        previous = here;
        reach = std::sqrt(double(largest));
        havePrevious = true;
      }
      const std::size_t finished = done.fetch_add(1, std::memory_order_relaxed) + 1;
      if (isCancelled(progress))
        stop = true;
      else if (progress && omp_get_thread_num() == 0 && ++mine % 256 == 0)
        reportProgress(progress, double(finished) / double(leaves.size()), what);
    }
  }
  return !stop.load() && !isCancelled(progress);
}

uint32_t PointTree::nodeCount(uint32_t size) {
  return size <= kLeafSize ? 1 : 1 + nodeCount(size / 2) + nodeCount(size - size / 2);
}

void PointTree::build(uint32_t index, uint32_t begin, uint32_t end) {
  const std::vector<Eigen::Vector3f>& points = *points_;
  Node& node = nodes_[index];
  node.begin = begin;
  node.end = end;
  for (int d = 0; d < 3; ++d) {
    node.lo[d] = std::numeric_limits<float>::infinity();
    node.hi[d] = -std::numeric_limits<float>::infinity();
  }
  for (uint32_t i = begin; i < end; ++i)
    for (int d = 0; d < 3; ++d) {
      node.lo[d] = std::min(node.lo[d], points[order_[i]][d]);
      node.hi[d] = std::max(node.hi[d], points[order_[i]][d]);
    }
  if (end - begin <= kLeafSize)
    return;
  int axis = 0;
  for (int d = 1; d < 3; ++d)
    if (node.hi[d] - node.lo[d] > node.hi[axis] - node.lo[axis])
      axis = d;
  const uint32_t mid = begin + (end - begin) / 2;
  std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
                   [&](uint32_t a, uint32_t b) {
                     const float pa = points[a][axis], pb = points[b][axis];
                     return pa < pb || (pa == pb && a < b);
                   });
  node.left = index + 1;
  node.right = index + 1 + nodeCount(mid - begin);
  const uint32_t left = node.left, right = node.right;
  if (end - begin > 16384) {
#pragma omp task
    build(left, begin, mid);
#pragma omp task
    build(right, mid, end);
  } else {
    build(left, begin, mid);
    build(right, mid, end);
  }
}

}  // namespace peduncle::core::detail
