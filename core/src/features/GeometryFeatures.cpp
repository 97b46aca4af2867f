#include "peduncle/core/features/GeometryFeatures.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <memory>
#include <string>

#include "features/FeatureBlocks.h"
#include "features/PointTree.h"

// PCL's normal estimation compiled here from its headers rather than linked from
// libpcl_features: that library (and libpcl_io, whose LZF the PCD reader had used) made every
// start of the command line about 0.1 s slower, binding symbols nothing calls. The same
// source, so the same normals (GeometryFeaturesTest compares them with the library's).
#define PCL_NO_PRECOMPILE
#include <pcl/features/normal_3d_omp.h>
#undef PCL_NO_PRECOMPILE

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

  /// Runs the search at `radius` for every point. It runs on a k-d tree of our own
  /// (PointTree.h): the same float distances and the same strict radius test as FLANN's, and
  /// this tree's results are sorted (by distance, then index), so every list is the one
  /// PCL's tree returns, found in about half the time.
  void share(double radius) {
    const auto& cloud = *getInputCloud();
    m_cloud = nullptr;  // nothing is held until this search is
    m_radius = 0;
    m_indices.assign(cloud.size(), {});
    m_squared.assign(cloud.size(), {});
    if (!getSortedResults())
      return;  // the order of unsorted results is FLANN's own: not shared
    std::vector<Eigen::Vector3f> points(cloud.size());
    std::vector<uint32_t> finite;
    finite.reserve(cloud.size());
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      points[i] = cloud[i].getVector3fMap();
      if (points[i].allFinite())
        finite.push_back(static_cast<uint32_t>(i));
    }
    const PointTree tree(points, std::move(finite));
    const std::vector<uint32_t> leaves = tree.leaves();
    const auto leafCount = static_cast<std::ptrdiff_t>(leaves.size());
    const auto squaredRadius = static_cast<float>(radius * radius);  // as PCL passes it
    std::atomic<std::size_t> total{0};
#pragma omp parallel
    {
      std::vector<std::pair<float, uint32_t>> found;
      std::vector<std::pair<uint32_t, float>> stack;
#pragma omp for schedule(dynamic, 16)
      for (std::ptrdiff_t l = 0; l < leafCount; ++l) {
        if (total.load(std::memory_order_relaxed) > kMaxShared)
          continue;
        const PointTree::Node& leaf = tree.node(leaves[static_cast<std::size_t>(l)]);
        for (uint32_t q = leaf.begin; q < leaf.end; ++q) {
          tree.within(tree.x(q), tree.y(q), tree.z(q), squaredRadius, found, stack);
          const uint32_t i = tree.pointAt(q);
          auto& indices = m_indices[i];
          auto& squared = m_squared[i];
          indices.resize(found.size());
          squared.resize(found.size());
          for (std::size_t k = 0; k < found.size(); ++k) {
            squared[k] = found[k].first;
            indices[k] = static_cast<pcl::index_t>(found[k].second);
          }
          total.fetch_add(found.size(), std::memory_order_relaxed);
        }
      }
    }
    if (total.load() > kMaxShared) {
      m_indices = {};
      m_squared = {};
      return;
    }
    m_cloud = &cloud;
    m_radius = radius;
  }

  /// Whether the searches of `cloud`'s points at `radius` are held: then neighboursOf answers.
  bool holds(const PointCloud& cloud, double radius) const {
    return &cloud == m_cloud && radius == m_radius;
  }
  const pcl::Indices& indicesOf(std::size_t i) const {
    return m_indices[i];
  }
  const std::vector<float>& squaredOf(std::size_t i) const {
    return m_squared[i];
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

/// Copies one histogram per point (`row(i)`, `bins` floats) into fm from `col`; a non-finite or
/// empty one becomes zeros.
template <typename Row>
void copyHistograms(const Row& row, int bins, FeatureMatrix& fm, int& col) {
  std::size_t fallbacks = 0;
#pragma omp parallel for schedule(static) reduction(+ : fallbacks)
  for (Eigen::Index i = 0; i < fm.rows(); ++i) {
    const float* h = row(static_cast<std::size_t>(i));
    bool finite = true;
    float sum = 0;
    for (int b = 0; b < bins; ++b) {
      finite = finite && std::isfinite(h[b]);
      sum += h[b];
    }
    if (!finite || sum <= 0.0f) {
      fm.values.row(i).segment(col, bins).setZero();
      ++fallbacks;
    } else {
      for (int b = 0; b < bins; ++b)
        fm.values(i, col + b) = h[b];
    }
  }
  fm.fallbackHistograms += fallbacks;
  col += bins;
}

/// pcl::computePairFeatures (PCL 1.13, features/src/pfh.cpp) restated operation for operation on
/// the same Eigen types, so that it compiles to the same SSE arithmetic as libpcl_features
/// (which has no FMA: GeometryFeaturesTest compares the histograms bit for bit), inlined where
/// the library's call cost a third of the FPFH time. Its verdict is not returned: FPFH ignores
/// it, a degenerate pair counting as zeros.
inline void pairFeatures(const Eigen::Vector4f& p1, const Eigen::Vector4f& n1,
                         const Eigen::Vector4f& p2, const Eigen::Vector4f& n2, float& f1, float& f2,
                         float& f3) {
  Eigen::Vector4f dp2p1 = p2 - p1;
  dp2p1[3] = 0.0f;
  const float f4 = dp2p1.norm();
  if (f4 == 0.0f) {
    f1 = f2 = f3 = 0.0f;
    return;
  }
  Eigen::Vector4f n1Copy = n1, n2Copy = n2;
  n1Copy[3] = n2Copy[3] = 0.0f;
  const float angle1 = n1Copy.dot(dp2p1) / f4;
  const float angle2 = n2Copy.dot(dp2p1) / f4;
  if (std::acos(std::fabs(angle1)) > std::acos(std::fabs(angle2))) {
    n1Copy = n2;
    n2Copy = n1;
    n1Copy[3] = n2Copy[3] = 0.0f;
    dp2p1 *= (-1);
    f3 = -angle2;
  } else {
    f3 = angle1;
  }
  Eigen::Vector4f v = dp2p1.cross3(n1Copy);
  v[3] = 0.0f;
  const float vNorm = v.norm();
  if (vNorm == 0.0f) {
    f1 = f2 = f3 = 0.0f;
    return;
  }
  v /= vNorm;
  Eigen::Vector4f w = n1Copy.cross3(v);
  v[3] = 0.0f;
  f2 = v.dot(n2Copy);
  w[3] = 0.0f;
  f1 = std::atan2(w.dot(n2Copy), n1Copy.dot(n2Copy));
}

/// The neighbours of each point at one radius (the point itself included) and their squared
/// distances, as PCL's estimators search for them: the shared search's lists when it holds
/// that radius, else a search of the tree (none for a point that is not finite: PCL skips it).
/// One per thread.
class NeighbourLists {
 public:
  NeighbourLists(const PclNeighbourhood& c, double radius)
      : m_c(c), m_radius(radius), m_shared(dynamic_cast<const SharedRadiusSearch*>(c.tree.get())) {
    if (m_shared && !m_shared->holds(*c.xyz, radius))
      m_shared = nullptr;
  }
  std::pair<const pcl::Indices*, const std::vector<float>*> of(std::ptrdiff_t i) {
    const auto at = static_cast<std::size_t>(i);
    if (m_shared)
      return {&m_shared->indicesOf(at), &m_shared->squaredOf(at)};
    m_found.clear();
    m_squared.clear();
    if (pcl::isFinite((*m_c.xyz)[at]))
      m_c.tree->radiusSearch(*m_c.xyz, static_cast<pcl::index_t>(i), m_radius, m_found, m_squared,
                             0);
    return {&m_found, &m_squared};
  }

 private:
  const PclNeighbourhood& m_c;
  double m_radius;
  const SharedRadiusSearch* m_shared;
  pcl::Indices m_found;
  std::vector<float> m_squared;
};

/// 1 / 2 pi in float, as PCL's histogram estimators keep it (d_pi_).
constexpr float kPclDPi = 1.0f / (2.0f * static_cast<float>(M_PI));

/// PCL's histogram bin of a feature at `position` in [0, 1): floor(bins x position), clamped.
inline int histogramBin(double position, int bins) {
  return std::clamp(static_cast<int>(std::floor(bins * position)), 0, bins - 1);
}

/// FPFH-33 at `radius` as PCL 1.13's FPFHEstimationOMP computes it over the same search: the
/// same pair features (pcl::computePairFeatures), binned, weighted by the inverse squared
/// distance and normalised in the same float and double arithmetic in the same order, so the
/// same histograms to the bit (GeometryFeaturesTest compares them with PCL's). What differs is
/// where things are kept: PCL stores each of the three SPFH histograms in a column-major matrix,
/// so its weighting pass read every bin of every neighbour from another cache line, and it
/// copies each neighbour list out of the search twice; here a point's 33 SPFH bins are
/// contiguous and a shared search's lists are read where they are.
void writeFpfh(const PclNeighbourhood& c, double radius, FeatureMatrix& fm, int& col) {
  constexpr int kBins = 11, kRow = 3 * kBins;
  const auto& xyz = *c.xyz;
  const auto& normals = *c.normals;
  const auto n = static_cast<std::ptrdiff_t>(xyz.size());
  // Zeroed row by row by the thread that fills it: its pages are first touched there, in
  // parallel, not all at once before.
  const std::unique_ptr<float[]> spfh(new float[xyz.size() * kRow]),
      fpfh(new float[xyz.size() * kRow]);
#pragma omp parallel
  {
    NeighbourLists lists(c, radius);
    // The simplified point feature histograms (PCL's computePointSPFHSignature).
#pragma omp for schedule(dynamic, 256)
    for (std::ptrdiff_t i = 0; i < n; ++i) {
      float* row = spfh.get() + static_cast<std::size_t>(i) * kRow;
      std::fill(row, row + kRow, 0.0f);
      const auto [indices, distances] = lists.of(i);
      if (indices->empty())
        continue;
      const Eigen::Vector4f p = xyz[static_cast<std::size_t>(i)].getVector4fMap();
      const Eigen::Vector4f np = normals[static_cast<std::size_t>(i)].getNormalVector4fMap();
      const float increment = 100.0f / static_cast<float>(indices->size() - 1);
      for (const pcl::index_t q : *indices) {
        if (q == i)
          continue;
        float f1, f2, f3;
        pairFeatures(p, np, xyz[static_cast<std::size_t>(q)].getVector4fMap(),
                     normals[static_cast<std::size_t>(q)].getNormalVector4fMap(), f1, f2, f3);
        row[histogramBin((f1 + M_PI) * kPclDPi, kBins)] += increment;
        row[kBins + histogramBin((f2 + 1.0) * 0.5, kBins)] += increment;
        row[2 * kBins + histogramBin((f3 + 1.0) * 0.5, kBins)] += increment;
      }
    }
    // Their weighted sums (PCL's weightPointSPFHSignature).
#pragma omp for schedule(dynamic, 256)
    for (std::ptrdiff_t i = 0; i < n; ++i) {
      float* h = fpfh.get() + static_cast<std::size_t>(i) * kRow;
      std::fill(h, h + kRow, 0.0f);
      const auto [indices, distances] = lists.of(i);
      if (indices->empty())
        continue;
      double sum[3] = {0.0, 0.0, 0.0};
      for (std::size_t k = 0; k < indices->size(); ++k) {
        if ((*distances)[k] == 0)
          continue;
        const float weight = 1.0f / (*distances)[k];
        const float* row = spfh.get() + static_cast<std::size_t>((*indices)[k]) * kRow;
        for (int f = 0; f < 3; ++f)
          for (int b = f * kBins; b < (f + 1) * kBins; ++b) {
            const float value = row[b] * weight;
            sum[f] += value;
            h[b] += value;
          }
      }
      for (int f = 0; f < 3; ++f) {
        const double factor = sum[f] != 0 ? 100.0 / sum[f] : 0.0;
        for (int b = f * kBins; b < (f + 1) * kBins; ++b)
          h[b] = static_cast<float>(h[b] * factor);
      }
    }
  }
  copyHistograms([&](std::size_t i) { return fpfh.get() + i * kRow; }, kRow, fm, col);
}

/// PFH-125 at `radius` as PCL 1.13's PFHEstimation computes it (computePointPFHSignature, no
/// cache): every pair of a point's neighbours (itself included), the later one of the search's
/// order first, gives the pair features (a degenerate pair counts as zeros, as PCL's member
/// computePairFeatures reports every pair as computed); f1, f2 and f3 in 5 bins each index one
/// of 125 bins, each pair adding 100 / pairs. A sum of equal increments, so the same histograms
/// to the bit in any order of points (GeometryFeaturesTest compares them with PCL's); the
/// points run in parallel where PCL's estimator runs on one thread.
void writePfh(const PclNeighbourhood& c, double radius, FeatureMatrix& fm, int& col) {
  constexpr int kSplit = 5, kRow = kSplit * kSplit * kSplit;
  const auto& xyz = *c.xyz;
  const auto& normals = *c.normals;
  const auto n = static_cast<std::ptrdiff_t>(xyz.size());
  const std::unique_ptr<float[]> pfh(new float[xyz.size() * kRow]);  // zeroed row by row
#pragma omp parallel
  {
    NeighbourLists lists(c, radius);
#pragma omp for schedule(dynamic, 64)
    for (std::ptrdiff_t i = 0; i < n; ++i) {
      float* h = pfh.get() + static_cast<std::size_t>(i) * kRow;
      std::fill(h, h + kRow, 0.0f);
      const pcl::Indices& indices = *lists.of(i).first;
      if (indices.size() < 2)
        continue;  // no pair: zeros
      const float increment =
          100.0f / static_cast<float>(indices.size() * (indices.size() - 1) / 2);
      for (std::size_t a = 0; a < indices.size(); ++a) {
        const auto pa = static_cast<std::size_t>(indices[a]);
        const Eigen::Vector4f p = xyz[pa].getVector4fMap();
        const Eigen::Vector4f np = normals[pa].getNormalVector4fMap();
        for (std::size_t b = 0; b < a; ++b) {
          const auto pb = static_cast<std::size_t>(indices[b]);
          float f1, f2, f3;
          pairFeatures(p, np, xyz[pb].getVector4fMap(), normals[pb].getNormalVector4fMap(), f1, f2,
                       f3);
          const int index = histogramBin((f1 + M_PI) * kPclDPi, kSplit) +
                            kSplit * histogramBin((f2 + 1.0) * 0.5, kSplit) +
                            kSplit * kSplit * histogramBin((f3 + 1.0) * 0.5, kSplit);
          h[index] += increment;
        }
      }
    }
  }
  copyHistograms([&](std::size_t i) { return pfh.get() + i * kRow; }, kRow, fm, col);
}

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
      writeFpfh(cloud, featureRadius, fm, col);
      break;
    case GeometryFeature::FpfhMultiScale:
      for (double scale : {1.0, 1.5, 2.0}) {
        reportProgress(progress, 0.2 + 0.2 * scale, "FPFH-33 at " + std::to_string(scale) + " r_I");
        writeFpfh(cloud, scale * featureRadius, fm, col);
        if (isCancelled(progress))
          return Error::cancelled();
      }
      break;
    case GeometryFeature::Pfh125:
      reportProgress(progress, 0.35, "PFH-125");
      writePfh(cloud, featureRadius, fm, col);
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
