#include "peduncle/core/label/OneClick.h"

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cmath>

#include "features/FeatureBlocks.h"
#include "peduncle/core/cloud/LabelSchema.h"
#include "peduncle/core/features/ContextFeatures.h"

namespace peduncle::core {

namespace {

float colourDistance(const Rgb& a, const Rgb& b) {
  const float dr = float(a[0]) - float(b[0]), dg = float(a[1]) - float(b[1]),
              db = float(a[2]) - float(b[2]);
  return std::sqrt(dr * dr + dg * dg + db * db);
}

float hueDistance(float a, float b) {
  const float d = std::fabs(a - b);
  return std::min(d, 360.0f - d);
}

/// The clicked colour: the mean hue of the click's neighbours within 1 cm whose hue is near its
/// own (one odd point does not set it), or RGB when the click is grey.
class ColourTest {
 public:
  ColourTest(const LabeledCloud& cloud, const pcl::KdTreeFLANN<pcl::PointXYZ>& tree, uint32_t seed,
             const ClickColour& params)
      : m_rgb(cloud.colours()),
        m_params(params),
        m_clicked(cloud.colours()[seed]),
        m_hsv(detail::pointHsv(cloud)) {
    const Eigen::Vector3f& own = m_hsv[seed];
    m_grey = own[1] < params.minSaturation;
    if (m_grey)
      return;
    pcl::Indices near;
    std::vector<float> dist2;
    tree.radiusSearch(pcl::index_t(seed), 0.01, near, dist2);
    double x = 0, y = 0;
    for (auto j : near) {
      const Eigen::Vector3f& c = m_hsv[std::size_t(j)];
      if (c[1] >= params.minSaturation && hueDistance(c[0], own[0]) <= 1.5f * params.hueTolerance) {
        x += std::cos(double(c[0]) * detail::kPi / 180.0);
        y += std::sin(double(c[0]) * detail::kPi / 180.0);
      }
    }
    m_hue = x == 0 && y == 0 ? own[0] : float(std::atan2(y, x) * 180.0 / detail::kPi);
    if (m_hue < 0)
      m_hue += 360.0f;
  }
  bool operator()(uint32_t k) const {
    if (m_grey)
      return colourDistance(m_rgb[k], m_clicked) <= m_params.rgbDistance;
    return m_hsv[k][1] >= m_params.minSaturation &&
           hueDistance(m_hsv[k][0], m_hue) <= m_params.hueTolerance;
  }

 private:
  const std::vector<Rgb>& m_rgb;
  ClickColour m_params;
  Rgb m_clicked;
  std::vector<Eigen::Vector3f> m_hsv;
  bool m_grey = false;
  float m_hue = 0;
};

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

/// What a one-click tool may take: any point but those labelled `barrier`, the class the
/// other tool labels (the fruit stops the stalk, the stalk the fruit), unless the click itself
/// is on such a point: the user says that label is wrong. Other plant may be relabelled:
/// accepted proposals put it on fruit and stalk points.
bool free(const LabeledCloud& cloud, uint32_t seed, uint32_t k, uint32_t barrier) {
  return cloud.labels()[k] != barrier || cloud.labels()[seed] == barrier;
}

}  // namespace

FruitPick pickFruit(const LabeledCloud& cloud, uint32_t seed, const FruitPickParams& params) {
  FruitPick pick;
  if (seed >= cloud.size())
    return pick;
  const auto& pos = cloud.positions();
  auto xyz = detail::toPcl(cloud);
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(xyz);
  const ColourTest colour(cloud, tree, seed, params.colour);
  auto fruitColour = [&](uint32_t k) { return colour(k) && free(cloud, seed, k, kPeduncle); };
  // The surface near the click that has the clicked colour: what the sphere is fitted to.
  LabeledCloud near;
  for (uint32_t i = 0; i < cloud.size(); ++i)
    if ((pos[i] - pos[seed]).norm() <= params.searchRadius && fruitColour(i))
      near.addPoint(pos[i], cloud.colours()[i]);
  if (!fitFruitSphere(near, pick.centre, pick.radius))
    return pick;
  pick.found = true;
  const float reach = params.reach * pick.radius, top = params.topCut * pick.radius;
  pick.points = connected(tree, cloud.size(), seed, params.linkRadius, [&](uint32_t k) {
    const Eigen::Vector3f d = pos[k] - pick.centre;
    return d.norm() <= reach && d.dot(params.up) <= top && fruitColour(k);
  });
  return pick;
}

std::vector<uint32_t> pickStalk(const LabeledCloud& cloud, uint32_t seed,
                                const StalkPickParams& params) {
  if (seed >= cloud.size())
    return {};
  const auto& pos = cloud.positions();
  auto xyz = detail::toPcl(cloud);
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(xyz);
  const ColourTest colour(cloud, tree, seed, params.colour);
  return connected(tree, cloud.size(), seed, params.neighbourRadius, [&](uint32_t k) {
    return (pos[k] - pos[seed]).norm() <= params.maxLength && free(cloud, seed, k, kPepper) &&
           colour(k);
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
