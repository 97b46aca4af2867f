#include "peduncle/core/features/GeometryFeatures.h"

#include <pcl/features/fpfh_omp.h>
#include <pcl/features/normal_3d_omp.h>
#include <pcl/features/pfh.h>

#include <cmath>
#include <string>

#include "features/FeatureBlocks.h"

namespace peduncle::core {

namespace detail {

pcl::PointCloud<pcl::PointXYZ>::Ptr toPcl(const LabeledCloud& cloud) {
  auto xyz = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  xyz->resize(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const auto& p = cloud.positions()[i];
    (*xyz)[i] = pcl::PointXYZ(p.x(), p.y(), p.z());
  }
  xyz->sensor_origin_.head<3>() = cloud.sensorPose().origin;
  return xyz;
}

namespace {

pcl::PointCloud<pcl::Normal>::Ptr normalsFor(const pcl::PointCloud<pcl::PointXYZ>::Ptr& xyz,
                                             const pcl::search::KdTree<pcl::PointXYZ>::Ptr& tree,
                                             const Eigen::Vector3f& sensor, double radius,
                                             std::size_t& fallbacks) {
  pcl::NormalEstimationOMP<pcl::PointXYZ, pcl::Normal> ne;
  ne.setInputCloud(xyz);
  ne.setSearchMethod(tree);
  ne.setRadiusSearch(radius);
  ne.setViewPoint(sensor.x(), sensor.y(), sensor.z());
  auto normals = pcl::make_shared<pcl::PointCloud<pcl::Normal>>();
  ne.compute(*normals);
  fallbacks = 0;
  for (std::size_t i = 0; i < normals->size(); ++i) {
    auto& n = (*normals)[i];
    if (std::isfinite(n.normal_x) && std::isfinite(n.normal_y) && std::isfinite(n.normal_z))
      continue;
    Eigen::Vector3f towards = sensor - (*xyz)[i].getVector3fMap();
    if (towards.norm() < 1e-9f)
      towards = -Eigen::Vector3f::UnitZ();
    towards.normalize();
    n.normal_x = towards.x();
    n.normal_y = towards.y();
    n.normal_z = towards.z();
    n.curvature = 0.0f;
    ++fallbacks;
  }
  return normals;
}

/// Copies one histogram per point into fm from `col`; a non-finite or empty one becomes zeros.
template <typename Histograms>
void copyHistograms(const Histograms& hist, int bins, FeatureMatrix& fm, int& col) {
  for (Eigen::Index i = 0; i < fm.rows(); ++i) {
    const float* h = hist[static_cast<std::size_t>(i)].histogram;
    bool finite = true;
    float sum = 0;
    for (int b = 0; b < bins; ++b) {
      finite = finite && std::isfinite(h[b]);
      sum += h[b];
    }
    if (!finite || sum <= 0.0f) {
      fm.values.row(i).segment(col, bins).setZero();
      ++fm.fallbackHistograms;
    } else {
      for (int b = 0; b < bins; ++b)
        fm.values(i, col + b) = h[b];
    }
  }
  col += bins;
}

/// Runs one of PCL's histogram estimators (FPFH-33, PFH-125) over the neighbourhood at `radius`
/// and appends its histogram columns.
template <typename Estimator>
void writeHistograms(const PclNeighbourhood& c, double radius, FeatureMatrix& fm, int& col) {
  Estimator estimator;
  estimator.setInputCloud(c.xyz);
  estimator.setInputNormals(c.normals);
  estimator.setSearchMethod(c.tree);
  estimator.setRadiusSearch(radius);
  typename Estimator::PointCloudOut hist;
  estimator.compute(hist);
  copyHistograms(hist, Estimator::PointCloudOut::PointType::descriptorSize(), fm, col);
}
using FpfhEstimator = pcl::FPFHEstimationOMP<pcl::PointXYZ, pcl::Normal, pcl::FPFHSignature33>;
using PfhEstimator = pcl::PFHEstimation<pcl::PointXYZ, pcl::Normal, pcl::PFHSignature125>;

}  // namespace

PclNeighbourhood pclNeighbourhood(const LabeledCloud& cloud, double normalRadius,
                                  std::size_t& normalFallbacks) {
  PclNeighbourhood c;
  c.xyz = toPcl(cloud);
  c.tree = pcl::make_shared<pcl::search::KdTree<pcl::PointXYZ>>();
  c.tree->setInputCloud(c.xyz);
  c.normals = normalsFor(c.xyz, c.tree, cloud.sensorPose().origin, normalRadius, normalFallbacks);
  return c;
}

Status writeGeometryColumns(GeometryFeature geometry, const PclNeighbourhood& cloud,
                            double featureRadius, FeatureMatrix& fm, int& col, Progress* progress) {
  switch (geometry) {
    case GeometryFeature::Fpfh33:
      reportProgress(progress, 0.35, "FPFH-33");
      writeHistograms<FpfhEstimator>(cloud, featureRadius, fm, col);
      break;
    case GeometryFeature::FpfhMultiScale:
      for (double scale : {1.0, 1.5, 2.0}) {
        reportProgress(progress, 0.2 + 0.2 * scale, "FPFH-33 at " + std::to_string(scale) + " r_I");
        writeHistograms<FpfhEstimator>(cloud, scale * featureRadius, fm, col);
        if (isCancelled(progress))
          return Error::cancelled();
      }
      break;
    case GeometryFeature::Pfh125:
      reportProgress(progress, 0.35, "PFH-125");
      writeHistograms<PfhEstimator>(cloud, featureRadius, fm, col);
      break;
    case GeometryFeature::None:
      break;
  }
  return {};
}

}  // namespace detail

std::vector<Eigen::Vector3f> estimateNormals(const LabeledCloud& cloud, double radius,
                                             std::size_t* fallbacks) {
  std::size_t fb = 0;
  const auto c = detail::pclNeighbourhood(cloud, radius, fb);
  if (fallbacks)
    *fallbacks = fb;
  std::vector<Eigen::Vector3f> out(c.normals->size());
  for (std::size_t i = 0; i < out.size(); ++i)
    out[i] = (*c.normals)[i].getNormalVector3fMap();
  return out;
}

}  // namespace peduncle::core
