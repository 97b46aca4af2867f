#include "features/NeighbourDistances.h"

#include "features/PointTree.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace peduncle::core::detail {

namespace {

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
  const PointTree tree(points, std::move(finite));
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
      const PointTree::Node& leaf = tree.node(leaves[static_cast<std::size_t>(l)]);
      for (uint32_t q = leaf.begin; q < leaf.end; ++q) {
        const Eigen::Vector3d here(tree.x(q), tree.y(q), tree.z(q));
        const float limit = havePrevious ? PointTree::limitAfter(previous, reach, here)
                                         : std::numeric_limits<float>::infinity();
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
