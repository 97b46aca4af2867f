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
  if (k < 1)
    return means;
  PointTree::nearestOfEach(points, static_cast<uint32_t>(k) + 1,  // the point itself first, at 0
                           [&](uint32_t i, std::vector<float>& best, float) {
                             means[i] = meanOfSquareRoots(best, k);
                             valid[i] = 1;
                           });
  return means;
}

}  // namespace peduncle::core::detail
