#include "peduncle/core/label/RegionGrow.h"

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "peduncle/core/features/GeometryFeatures.h"

namespace peduncle::core {

struct RegionGrower::Data {
  pcl::PointCloud<pcl::PointXYZ>::Ptr xyz;
  /// Unsorted results: growth does not care about the order of neighbours.
  pcl::KdTreeFLANN<pcl::PointXYZ> tree{false};
  std::vector<Rgb> colours;
  std::vector<Eigen::Vector3f> normals;  ///< unit, or NaN when unusable
  std::vector<char> usable;              ///< finite position and normal
};

namespace {

constexpr double kPi = 3.14159265358979323846;

const std::vector<Eigen::Vector3f>& noNormals() {
  static const std::vector<Eigen::Vector3f> none;
  return none;
}

}  // namespace

RegionGrower::RegionGrower() = default;

RegionGrower::RegionGrower(const LabeledCloud& cloud, float normalRadius, Progress* progress) {
  if (cloud.empty())
    return;
  if (isCancelled(progress)) {
    m_cancelled = true;
    return;
  }
  reportProgress(progress, 0.0, "Estimating normals");
  build(cloud, estimateNormals(cloud, normalRadius), progress);
}

RegionGrower::RegionGrower(const LabeledCloud& cloud, std::vector<Eigen::Vector3f> normals,
                           Progress* progress) {
  if (normals.size() != cloud.size())
    throw std::invalid_argument("RegionGrower: " + std::to_string(normals.size()) +
                                " normals for a cloud of " + std::to_string(cloud.size()) +
                                " points");
  if (cloud.empty())
    return;
  build(cloud, std::move(normals), progress);
}

void RegionGrower::build(const LabeledCloud& cloud, std::vector<Eigen::Vector3f> normals,
                         Progress* progress) {
  if (isCancelled(progress)) {
    m_cancelled = true;
    return;
  }
  reportProgress(progress, 0.5, "Building the search tree");
  auto data = std::make_shared<Data>();
  const std::size_t n = cloud.size();
  data->xyz = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  data->xyz->resize(n);
  data->usable.assign(n, 1);
  bool dense = true;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3f& p = cloud.positions()[i];
    (*data->xyz)[i] = pcl::PointXYZ(p.x(), p.y(), p.z());
    Eigen::Vector3f& normal = normals[i];
    const float length = normal.norm();
    if (std::isfinite(length) && length > 0.0f)
      normal /= length;
    else
      normal.setConstant(std::numeric_limits<float>::quiet_NaN());
    if (!p.allFinite()) {
      dense = false;
      data->usable[i] = 0;
    } else if (!normal.allFinite()) {
      data->usable[i] = 0;
    }
  }
  // Non-dense: the tree leaves out the non-finite points and maps indices back itself.
  data->xyz->is_dense = dense;
  data->tree.setInputCloud(data->xyz);
  data->colours = cloud.colours();
  data->normals = std::move(normals);
  if (isCancelled(progress)) {
    m_cancelled = true;
    return;
  }
  m_data = std::move(data);
  reportProgress(progress, 1.0, "Search tree ready");
}

std::size_t RegionGrower::size() const {
  return m_data ? m_data->colours.size() : 0;
}

const std::vector<Eigen::Vector3f>& RegionGrower::normals() const {
  return m_data ? m_data->normals : noNormals();
}

std::vector<uint32_t> RegionGrower::grow(uint32_t seed, const RegionGrowParams& params,
                                         const std::vector<bool>* blocked) const {
  const std::size_t n = size();
  if (blocked && blocked->size() != n)
    throw std::invalid_argument("RegionGrower::grow: blocked mask of " +
                                std::to_string(blocked->size()) + " entries for " +
                                std::to_string(n) + " points");
  if (seed >= n || (blocked && (*blocked)[seed]))
    return {};
  const Data& d = *m_data;
  if (!d.usable[seed] || !(params.neighbourRadius > 0.0f))
    return {seed};

  // |dot| >= cos(angle); a little slack so that equal normals pass at 0 degrees.
  const float cosMin =
      params.maxNormalAngleDeg >= 90.0f
          ? -1.0f
          : static_cast<float>(std::cos(params.maxNormalAngleDeg * kPi / 180.0)) - 1e-6f;
  const float colourMax2 =
      params.maxColourDistance < 0.0f ? -1.0f : params.maxColourDistance * params.maxColourDistance;
  const std::size_t limit = params.maxPoints == 0 ? n : params.maxPoints;
  const Rgb& seedColour = d.colours[seed];
  auto colourFits = [&](const Rgb& c) {
    const float dr = float(c[0]) - float(seedColour[0]);
    const float dg = float(c[1]) - float(seedColour[1]);
    const float db = float(c[2]) - float(seedColour[2]);
    return dr * dr + dg * dg + db * db <= colourMax2;
  };

  enum : uint8_t { kUnseen = 0, kInRegion = 1, kNever = 2 };
  std::vector<uint8_t> state(n, kUnseen);
  std::vector<uint32_t> region{seed};  // also the breadth-first queue
  state[seed] = kInRegion;
  pcl::Indices neighbours;
  std::vector<float> sqrDistances;
  for (std::size_t head = 0; head < region.size() && region.size() < limit; ++head) {
    const uint32_t i = region[head];
    d.tree.radiusSearch(static_cast<pcl::index_t>(i), params.neighbourRadius, neighbours,
                        sqrDistances);
    const Eigen::Vector3f& ni = d.normals[i];
    for (const pcl::index_t k : neighbours) {
      const auto j = static_cast<uint32_t>(k);
      if (state[j] != kUnseen)
        continue;
      // Conditions that do not depend on where j is reached from rule it out for good.
      if (!d.usable[j] || (blocked && (*blocked)[j]) || !colourFits(d.colours[j])) {
        state[j] = kNever;
        continue;
      }
      // The angle does: j may still join from another point. (Written so a NaN tolerance
      // admits nothing.)
      if (!(std::abs(ni.dot(d.normals[j])) >= cosMin))
        continue;
      state[j] = kInRegion;
      region.push_back(j);
      if (region.size() >= limit)
        break;
    }
  }
  std::sort(region.begin(), region.end());
  return region;
}

}  // namespace peduncle::core
