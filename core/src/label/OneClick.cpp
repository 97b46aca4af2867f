#include "peduncle/core/label/OneClick.h"

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "features/FeatureBlocks.h"
#include "peduncle/core/features/ContextFeatures.h"

namespace peduncle::core {

namespace {

float colourDistance(const Rgb& a, const Rgb& b) {
  const float dr = float(a[0]) - float(b[0]), dg = float(a[1]) - float(b[1]),
              db = float(a[2]) - float(b[2]);
  return std::sqrt(dr * dr + dg * dg + db * db);
}

/// Breadth-first from `seed` through neighbours within `radius` that `accept` takes.
template <typename Accept>
std::vector<uint32_t> connected(const pcl::KdTreeFLANN<pcl::PointXYZ>& tree, std::size_t size,
                                uint32_t seed, float radius, Accept&& accept) {
  std::vector<char> seen(size, 0);
  std::vector<uint32_t> out{seed}, queue{seed};
  seen[seed] = 1;
  pcl::Indices near;
  std::vector<float> dist2;
  while (!queue.empty()) {
    const uint32_t i = queue.back();
    queue.pop_back();
    tree.radiusSearch(pcl::index_t(i), radius, near, dist2);
    for (auto j : near) {
      const auto k = static_cast<uint32_t>(j);
      if (seen[k] || !accept(k))
        continue;
      seen[k] = 1;
      out.push_back(k);
      queue.push_back(k);
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

FruitPick pickFruit(const LabeledCloud& cloud, uint32_t seed, const FruitPickParams& params) {
  FruitPick pick;
  if (seed >= cloud.size())
    return pick;
  const auto& pos = cloud.positions();
  const auto& rgb = cloud.colours();
  const Rgb clicked = rgb[seed];
  // The surface near the click that has the clicked colour: what the sphere is fitted to.
  LabeledCloud near;
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if ((pos[i] - pos[seed]).norm() <= params.searchRadius &&
        colourDistance(rgb[i], clicked) <= params.colourDistance)
      near.addPoint(pos[i], rgb[i]);
  if (!fitFruitSphere(near, pick.centre, pick.radius))
    return pick;
  pick.found = true;
  const float reach = params.reach * pick.radius, top = params.topCut * pick.radius;
  auto xyz = detail::toPcl(cloud);
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(xyz);
  pick.points = connected(tree, cloud.size(), seed, params.linkRadius, [&](uint32_t k) {
    const Eigen::Vector3f d = pos[k] - pick.centre;
    return d.norm() <= reach && d.dot(params.up) <= top &&
           colourDistance(rgb[k], clicked) <= params.colourDistance;
  });
  return pick;
}

std::vector<uint32_t> pickStalk(const LabeledCloud& cloud, uint32_t seed,
                                const StalkPickParams& params) {
  if (seed >= cloud.size())
    return {};
  const auto& pos = cloud.positions();
  const auto& rgb = cloud.colours();
  auto xyz = detail::toPcl(cloud);
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(xyz);
  // The shape test, computed for the points growth reaches (-1 = not yet).
  std::vector<float> linearity(cloud.size(), -1.0f);
  pcl::Indices near;
  std::vector<float> dist2;
  auto linear = [&](uint32_t k) {
    if (linearity[k] < 0) {
      tree.radiusSearch(pcl::index_t(k), params.shapeRadius, near, dist2);
      Eigen::Vector3f mean = Eigen::Vector3f::Zero();
      for (auto j : near)
        mean += pos[std::size_t(j)];
      mean /= float(std::max<std::size_t>(1, near.size()));
      Eigen::Matrix3f cov = Eigen::Matrix3f::Zero();
      for (auto j : near) {
        const Eigen::Vector3f d = pos[std::size_t(j)] - mean;
        cov += d * d.transpose();
      }
      const Eigen::Vector3f ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3f>(cov).eigenvalues();
      const float total = ev.sum();
      linearity[k] = near.size() < 4 || total <= 0 ? 0.0f : ev[2] / total;
    }
    return linearity[k] >= params.minLinearity;
  };
  const Rgb clicked = rgb[seed];
  if (!linear(seed))
    return {seed};
  return connected(tree, cloud.size(), seed, params.neighbourRadius, [&](uint32_t k) {
    return (pos[k] - pos[seed]).norm() <= params.maxLength &&
           colourDistance(rgb[k], clicked) <= params.colourDistance && linear(k);
  });
}

std::vector<uint32_t> proposalCluster(const std::vector<Eigen::Vector3f>& positions,
                                      const std::vector<uint32_t>& proposal, uint32_t seed,
                                      float tolerance) {
  if (seed >= positions.size() || seed >= proposal.size() || proposal[seed] == 0 ||
      !positions[seed].allFinite())
    return {};
  const uint32_t cls = proposal[seed];
  std::vector<uint32_t> same;  // the class's points; the kd-tree's index k is same[k]
  const std::size_t n = std::min(positions.size(), proposal.size());
  for (std::size_t i = 0; i < n; ++i)
    if (proposal[i] == cls && positions[i].allFinite())
      same.push_back(static_cast<uint32_t>(i));
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  cloud->reserve(same.size());
  for (uint32_t i : same)
    cloud->push_back(pcl::PointXYZ(positions[i].x(), positions[i].y(), positions[i].z()));
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(cloud);
  std::vector<int> found;
  std::vector<float> d2;
  if (!(tolerance > 0)) {
    // Three times the median distance to the nearest other point of the class (on up to 2,000
    // of them; coincident points, as fused views make, do not count): a gap of several
    // spacings separates two clusters, the sampling does not.
    std::vector<float> nearest;
    const std::size_t step = std::max<std::size_t>(1, same.size() / 2000);
    for (std::size_t s = 0; s < same.size(); s += step) {
      const int k = tree.nearestKSearch((*cloud)[s], 8, found, d2);
      for (int j = 1; j < k; ++j)
        if (d2[static_cast<std::size_t>(j)] > 1e-12f) {
          nearest.push_back(std::sqrt(d2[static_cast<std::size_t>(j)]));
          break;
        }
    }
    if (nearest.empty())
      return {seed};
    std::nth_element(nearest.begin(), nearest.begin() + nearest.size() / 2, nearest.end());
    tolerance = std::max(1e-4f, 3.0f * nearest[nearest.size() / 2]);
  }
  // Only the seed's cluster is wanted: grow it from the seed, one radius search per point.
  const auto start =
      static_cast<std::size_t>(std::lower_bound(same.begin(), same.end(), seed) - same.begin());
  std::vector<uint8_t> taken(same.size(), 0);
  std::vector<std::size_t> stack{start};
  taken[start] = 1;
  std::vector<uint32_t> out;
  while (!stack.empty()) {
    const std::size_t at = stack.back();
    stack.pop_back();
    out.push_back(same[at]);
    tree.radiusSearch((*cloud)[at], tolerance, found, d2);
    for (int k : found)
      if (!taken[static_cast<std::size_t>(k)]) {
        taken[static_cast<std::size_t>(k)] = 1;
        stack.push_back(static_cast<std::size_t>(k));
      }
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace peduncle::core
