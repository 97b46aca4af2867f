#include "peduncle/core/features/ContextFeatures.h"

#include <pcl/console/print.h>
#include <pcl/sample_consensus/ransac.h>
#include <pcl/sample_consensus/sac_model_sphere.h>

#include <algorithm>
#include <cmath>

#include "features/FeatureBlocks.h"

namespace peduncle::core {

bool fitFruitSphere(const LabeledCloud& cloud, Eigen::Vector3f& centre, float& radius) {
  centre = Eigen::Vector3f::Zero();
  for (const auto& p : cloud.positions())
    centre += p;
  centre /= static_cast<float>(std::max<std::size_t>(1, cloud.size()));
  radius = 0.04f;
  if (cloud.size() < 50)
    return false;
  // A fit that finds no sphere is an answer here (the fallback above), not an error to print:
  // PCL's console says "RANSAC found no model" on stderr otherwise, in the middle of a
  // command's output.
  static const bool quiet = [] {
    if (pcl::console::getVerbosityLevel() > pcl::console::L_ALWAYS)
      pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
    return true;
  }();
  (void)quiet;
  auto xyz = detail::toPcl(cloud);
  // Deterministic: PCL seeds the model's sampler with a fixed value unless asked not to.
  auto model = pcl::make_shared<pcl::SampleConsensusModelSphere<pcl::PointXYZ>>(xyz);
  model->setRadiusLimits(0.025, 0.06);
  pcl::RandomSampleConsensus<pcl::PointXYZ> ransac(model, 0.004);
  ransac.setMaxIterations(3000);
  if (!ransac.computeModel())
    return false;
  Eigen::VectorXf coefficients;
  ransac.getModelCoefficients(coefficients);
  pcl::Indices inliers;
  ransac.getInliers(inliers);
  if (coefficients.size() != 4 || inliers.size() < std::max<std::size_t>(30, cloud.size() / 50))
    return false;
  centre = coefficients.head<3>();
  radius = coefficients[3];
  return true;
}

namespace detail {

void writeContextColumns(const LabeledCloud& cloud, const std::vector<Eigen::Vector3f>& hsv,
                         const PclNeighbourhood& neighbourhood, FeatureMatrix& fm, int& col) {
  Eigen::Vector3f centre;
  float radius;
  fm.fruitFound = fitFruitSphere(cloud, centre, radius);
  fm.fruitCentre = centre;
  fm.fruitRadius = radius;
  const Eigen::Vector3f up(0.0f, -1.0f, 0.0f);  // gravity along the sensor's +y
  const float contrastRadius = 0.015f;
  const auto n = static_cast<Eigen::Index>(cloud.size());
  const auto& tree = *neighbourhood.tree;
  const auto& normals = *neighbourhood.normals;
#pragma omp parallel for schedule(dynamic, 256)
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const Eigen::Vector3f d = cloud.positions()[k] - centre;
    const float height = d.dot(up);
    const Eigen::Vector3f horizontal = d - height * up;
    pcl::Indices near;
    std::vector<float> dist2;
    tree.radiusSearch(static_cast<pcl::index_t>(i), contrastRadius, near, dist2);
    double v = 0, hx = 0, hy = 0;
    for (auto j : near) {
      const auto& c = hsv[static_cast<std::size_t>(j)];
      v += c[2];
      hx += std::cos(c[0] * kPi / 180.0);
      hy += std::sin(c[0] * kPi / 180.0);
    }
    const double count = std::max<std::size_t>(1, near.size());
    const auto& own = hsv[k];
    double hueDiff = 0;
    if (hx != 0 || hy != 0) {
      hueDiff = own[0] - std::atan2(hy, hx) * 180.0 / kPi;
      hueDiff = std::remainder(hueDiff, 360.0) / 180.0;  // -1..1
    }
    fm.values(i, col + 0) = height / radius;
    fm.values(i, col + 1) = horizontal.norm() / radius;
    fm.values(i, col + 2) = normals[k].getNormalVector3fMap().dot(up);
    fm.values(i, col + 3) = static_cast<float>(own[2] - v / count);
    fm.values(i, col + 4) = static_cast<float>(hueDiff);
  }
  col += kContextColumns;
}

}  // namespace detail

}  // namespace peduncle::core
