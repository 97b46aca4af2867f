#include "peduncle/core/eval/Review.h"

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
// The template is instantiated here rather than taken from libpcl_segmentation: that library
// depends on libpcl_ml, which carries its own copy of libsvm whose svm_* symbols would shadow
// libsvm's in peduncle_core (svm_save_model crashed on our models).
#include <pcl/segmentation/impl/extract_clusters.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace peduncle::core {

namespace {

void requireSize(std::size_t got, std::size_t points, const char* what) {
  if (got != points)
    throw std::invalid_argument(std::string("review: ") + std::to_string(got) + " " + what +
                                " for a cloud of " + std::to_string(points) + " points");
}

}  // namespace

std::vector<Outcome> outcomesAt(const LabeledCloud& cloud, const std::vector<float>& scores,
                                double threshold, const ClassRoles& roles) {
  requireSize(scores.size(), cloud.size(), "scores");
  const auto& labels = cloud.labels();
  std::vector<Outcome> out(cloud.size(), Outcome::Unlabelled);
  for (std::size_t i = 0; i < out.size(); ++i) {
    const int role = roles.roleOf(labels[i]);
    if (role == 0)
      continue;
    const bool predicted = scores[i] >= threshold;
    if (role > 0)
      out[i] = predicted ? Outcome::TruePositive : Outcome::FalseNegative;
    else
      out[i] = predicted ? Outcome::FalsePositive : Outcome::TrueNegative;
  }
  return out;
}

Confusion countOutcomes(const std::vector<Outcome>& outcomes) {
  Confusion c;
  for (Outcome o : outcomes) {
    switch (o) {
      case Outcome::TruePositive:
        ++c.tp;
        break;
      case Outcome::FalsePositive:
        ++c.fp;
        break;
      case Outcome::FalseNegative:
        ++c.fn;
        break;
      case Outcome::TrueNegative:
        ++c.tn;
        break;
      case Outcome::Unlabelled:
        break;
    }
  }
  return c;
}

std::vector<OutcomeCluster> clusterOutcomes(const LabeledCloud& cloud,
                                            const std::vector<float>& scores,
                                            const std::vector<Outcome>& outcomes, Outcome which,
                                            const ClusterParams& params) {
  requireSize(scores.size(), cloud.size(), "scores");
  requireSize(outcomes.size(), cloud.size(), "outcomes");
  if (which == Outcome::Unlabelled)
    throw std::invalid_argument("review: cannot cluster unlabelled points");
  if (!(params.tolerance > 0))
    throw std::invalid_argument("review: the cluster tolerance must be positive");

  // The selected points, compacted: the kd-tree holds only them.
  std::vector<uint32_t> selected;
  const auto& positions = cloud.positions();
  for (std::size_t i = 0; i < outcomes.size(); ++i)
    if (outcomes[i] == which && positions[i].allFinite() && std::isfinite(scores[i]))
      selected.push_back(static_cast<uint32_t>(i));
  std::vector<OutcomeCluster> clusters;
  if (selected.empty() || selected.size() < params.minPoints)
    return clusters;

  pcl::PointCloud<pcl::PointXYZ>::Ptr xyz(new pcl::PointCloud<pcl::PointXYZ>);
  xyz->resize(selected.size());
  for (std::size_t k = 0; k < selected.size(); ++k) {
    const Eigen::Vector3f& p = positions[selected[k]];
    (*xyz)[k] = pcl::PointXYZ(p.x(), p.y(), p.z());
  }
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>(false));
  tree->setInputCloud(xyz);
  constexpr auto kIntMax = static_cast<std::size_t>(std::numeric_limits<int>::max());
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> extraction;
  extraction.setClusterTolerance(params.tolerance);
  extraction.setMinClusterSize(static_cast<pcl::uindex_t>(std::min(params.minPoints, kIntMax)));
  extraction.setMaxClusterSize(static_cast<pcl::uindex_t>(
      params.maxPoints == 0 ? kIntMax : std::min(params.maxPoints, kIntMax)));
  extraction.setSearchMethod(tree);
  extraction.setInputCloud(xyz);
  std::vector<pcl::PointIndices> found;
  extraction.extract(found);

  clusters.reserve(found.size());
  for (const auto& f : found) {
    OutcomeCluster c;
    c.indices.reserve(f.indices.size());
    for (auto k : f.indices)
      c.indices.push_back(selected[static_cast<std::size_t>(k)]);
    std::sort(c.indices.begin(), c.indices.end());
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    double scoreSum = 0, scoreMax = -std::numeric_limits<double>::infinity();
    for (uint32_t i : c.indices) {
      sum += positions[i].cast<double>();
      c.bounds.extend(positions[i]);
      scoreSum += scores[i];
      scoreMax = std::max(scoreMax, double(scores[i]));
    }
    const double n = double(c.indices.size());
    c.centroid = (sum / n).cast<float>();
    c.meanScore = scoreSum / n;
    c.maxScore = scoreMax;
    clusters.push_back(std::move(c));
  }

  const bool ascending = which == Outcome::FalseNegative || which == Outcome::TrueNegative;
  auto firstIndex = [](const OutcomeCluster& a, const OutcomeCluster& b) {
    return a.indices.front() < b.indices.front();
  };
  if (params.order == ClusterOrder::BySize) {
    std::sort(clusters.begin(), clusters.end(), [&](const auto& a, const auto& b) {
      if (a.indices.size() != b.indices.size())
        return a.indices.size() > b.indices.size();
      return firstIndex(a, b);
    });
  } else {
    std::sort(clusters.begin(), clusters.end(), [&](const auto& a, const auto& b) {
      if (a.meanScore != b.meanScore)
        return ascending ? a.meanScore < b.meanScore : a.meanScore > b.meanScore;
      return firstIndex(a, b);
    });
  }
  return clusters;
}

}  // namespace peduncle::core
