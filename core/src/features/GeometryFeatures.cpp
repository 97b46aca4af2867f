#include "peduncle/core/features/GeometryFeatures.h"

#include <pcl/features/fpfh_omp.h>
#include <pcl/features/normal_3d_omp.h>
#include <pcl/features/pfh.h>

#include <atomic>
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

/// A k-d tree that runs one radius search per point of its cloud up front, in parallel, and
/// answers PCL's feature estimators (normals, FPFH's two passes, PFH) from those results when
/// they ask for the same cloud and radius: one search where there were three. Every other
/// query goes to the k-d tree itself. The results are the tree's own, so the features are
/// exactly those of separate searches.
class SharedRadiusSearch : public pcl::search::KdTree<pcl::PointXYZ> {
 public:
  using Base = pcl::search::KdTree<pcl::PointXYZ>;
  using Base::radiusSearch;
  /// Neighbours kept at most (indices and squared distances, 8 bytes each); past that the
  /// searches are not shared.
  static constexpr std::size_t kMaxShared = std::size_t{1} << 26;

  void share(double radius) {
    const auto& cloud = *getInputCloud();
    const auto n = static_cast<std::ptrdiff_t>(cloud.size());
    m_indices.assign(cloud.size(), {});
    m_squared.assign(cloud.size(), {});
    std::atomic<std::size_t> total{0};
#pragma omp parallel for schedule(dynamic, 256)
    for (std::ptrdiff_t i = 0; i < n; ++i) {
      if (total.load(std::memory_order_relaxed) > kMaxShared)
        continue;
      const auto k = static_cast<std::size_t>(i);
      Base::radiusSearch(cloud, static_cast<pcl::index_t>(i), radius, m_indices[k], m_squared[k],
                         0);
      total.fetch_add(m_indices[k].size(), std::memory_order_relaxed);
    }
    if (total.load() > kMaxShared) {
      m_indices = {};
      m_squared = {};
      return;
    }
    m_cloud = &cloud;
    m_radius = radius;
  }

  int radiusSearch(const PointCloud& cloud, pcl::index_t index, double radius,
                   pcl::Indices& indices, std::vector<float>& squared,
                   unsigned int maxNeighbours = 0) const override {
    if (&cloud != m_cloud || radius != m_radius || maxNeighbours != 0 || index < 0 ||
        static_cast<std::size_t>(index) >= m_indices.size())
      return Base::radiusSearch(cloud, index, radius, indices, squared, maxNeighbours);
    indices = m_indices[static_cast<std::size_t>(index)];
    squared = m_squared[static_cast<std::size_t>(index)];
    return static_cast<int>(indices.size());
  }

 private:
  const PointCloud* m_cloud = nullptr;
  double m_radius = 0;
  std::vector<pcl::Indices> m_indices;
  std::vector<std::vector<float>> m_squared;
};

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
                                  std::size_t& normalFallbacks, bool shareSearch) {
  PclNeighbourhood c;
  c.xyz = toPcl(cloud);
  auto tree = pcl::make_shared<SharedRadiusSearch>();
  tree->setInputCloud(c.xyz);
  if (shareSearch)
    tree->share(normalRadius);
  c.tree = tree;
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
  const auto c = detail::pclNeighbourhood(cloud, radius, fb, false);
  if (fallbacks)
    *fallbacks = fb;
  std::vector<Eigen::Vector3f> out(c.normals->size());
  for (std::size_t i = 0; i < out.size(); ++i)
    out[i] = (*c.normals)[i].getNormalVector3fMap();
  return out;
}

}  // namespace peduncle::core
