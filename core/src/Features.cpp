#include "peduncle/core/Features.h"

#include <pcl/features/fpfh_omp.h>
#include <pcl/features/normal_3d_omp.h>
#include <pcl/features/pfh.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

namespace peduncle::core {

namespace {

const char* geometryName(GeometryFeature g) {
  switch (g) {
    case GeometryFeature::Fpfh33:
      return "fpfh";
    case GeometryFeature::Pfh125:
      return "pfh";
    case GeometryFeature::None:
      break;
  }
  return "none";
}

int geometryBins(GeometryFeature g) {
  return g == GeometryFeature::Fpfh33 ? 33 : g == GeometryFeature::Pfh125 ? 125 : 0;
}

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

}  // namespace

Eigen::Vector3f rgbToHsv(const Rgb& rgb) {
  const float r = rgb[0], g = rgb[1], b = rgb[2];
  const float mx = std::max({r, g, b}), mn = std::min({r, g, b});
  const float v = mx / 255.0f;
  if (mx == 0.0f)
    return {0.0f, 0.0f, 0.0f};
  const float diff = mx - mn;
  const float s = diff / mx;
  if (diff == 0.0f)
    return {0.0f, s, v};
  float h;
  if (r == mx)
    h = 60.0f * (g - b) / diff;
  else if (g == mx)
    h = 60.0f * (2.0f + (b - r) / diff);
  else
    h = 60.0f * (4.0f + (r - g) / diff);
  if (h < 0.0f)
    h += 360.0f;
  if (h >= 360.0f)
    h -= 360.0f;
  return {h, s, v};
}

Result<FeatureConfig> FeatureConfig::fromList(const std::string& list) {
  FeatureConfig c;
  c.hsv = false;
  c.geometry = GeometryFeature::None;
  std::stringstream in(list);
  std::string item;
  while (std::getline(in, item, ',')) {
    item.erase(0, item.find_first_not_of(" \t"));
    item.erase(item.find_last_not_of(" \t") + 1);
    if (item.empty())
      continue;
    if (item == "hsv") {
      c.hsv = true;
    } else if (item == "fpfh" || item == "pfh") {
      const GeometryFeature g = item == "fpfh" ? GeometryFeature::Fpfh33 : GeometryFeature::Pfh125;
      if (c.geometry != GeometryFeature::None && c.geometry != g)
        return Error{"", "--features: choose one of fpfh and pfh"};
      c.geometry = g;
    } else {
      return Error{"", "--features: unknown feature '" + item + "' (known: hsv, fpfh, pfh)"};
    }
  }
  if (!c.hsv && c.geometry == GeometryFeature::None)
    return Error{"", "--features: the list is empty (known: hsv, fpfh, pfh)"};
  return c;
}

std::string FeatureConfig::toList() const {
  std::string s = hsv ? "hsv" : "";
  if (geometry != GeometryFeature::None)
    s += std::string(s.empty() ? "" : ",") + geometryName(geometry);
  return s;
}

std::string FeatureConfig::toJson() const {
  nlohmann::ordered_json j;
  j["hsv"] = hsv;
  j["geometry"] = geometryName(geometry);
  j["normal_radius"] = normalRadius;
  j["feature_radius"] = featureRadius;
  return j.dump();
}

Result<FeatureConfig> FeatureConfig::fromJson(const std::string& text) {
  try {
    const auto j = nlohmann::json::parse(text);
    FeatureConfig c;
    c.hsv = j.at("hsv").get<bool>();
    const std::string g = j.at("geometry").get<std::string>();
    if (g == "fpfh")
      c.geometry = GeometryFeature::Fpfh33;
    else if (g == "pfh")
      c.geometry = GeometryFeature::Pfh125;
    else if (g == "none")
      c.geometry = GeometryFeature::None;
    else
      return Error{"", "unknown geometry feature '" + g + "'"};
    c.normalRadius = j.at("normal_radius").get<double>();
    c.featureRadius = j.at("feature_radius").get<double>();
    if (!(c.normalRadius > 0) || !(c.featureRadius > 0))
      return Error{"", "feature radii must be positive"};
    return c;
  } catch (const std::exception& e) {
    return Error{"", std::string("bad feature configuration: ") + e.what()};
  }
}

int FeatureConfig::dimension() const {
  return (hsv ? 3 : 0) + geometryBins(geometry);
}

std::vector<std::string> FeatureConfig::columnNames() const {
  std::vector<std::string> names;
  if (hsv)
    names.insert(names.end(), {"h", "s", "v"});
  for (int b = 0; b < geometryBins(geometry); ++b)
    names.push_back(std::string(geometryName(geometry)) + "_" + std::to_string(b));
  return names;
}

std::vector<Eigen::Vector3f> estimateNormals(const LabeledCloud& cloud, double radius,
                                             std::size_t* fallbacks) {
  auto xyz = toPcl(cloud);
  auto tree = pcl::make_shared<pcl::search::KdTree<pcl::PointXYZ>>();
  tree->setInputCloud(xyz);
  std::size_t fb = 0;
  auto normals = normalsFor(xyz, tree, cloud.sensorPose().origin, radius, fb);
  if (fallbacks)
    *fallbacks = fb;
  std::vector<Eigen::Vector3f> out(normals->size());
  for (std::size_t i = 0; i < out.size(); ++i)
    out[i] = (*normals)[i].getNormalVector3fMap();
  return out;
}

Result<FeatureMatrix> computeFeatures(const LabeledCloud& cloud, const FeatureConfig& config,
                                      Progress* progress) {
  if (cloud.empty())
    return Error{"", "the cloud has no points"};
  if (config.dimension() == 0)
    return Error{"", "no features selected"};
  FeatureMatrix fm;
  const auto n = static_cast<Eigen::Index>(cloud.size());
  fm.values.resize(n, config.dimension());
  fm.columns = config.columnNames();
  int col = 0;
  if (config.hsv) {
    for (Eigen::Index i = 0; i < n; ++i)
      fm.values.row(i).head<3>() = rgbToHsv(cloud.colours()[i]);
    col = 3;
  }
  if (config.geometry != GeometryFeature::None) {
    reportProgress(progress, 0.05, "Normals");
    auto xyz = toPcl(cloud);
    auto tree = pcl::make_shared<pcl::search::KdTree<pcl::PointXYZ>>();
    tree->setInputCloud(xyz);
    auto normals =
        normalsFor(xyz, tree, cloud.sensorPose().origin, config.normalRadius, fm.fallbackNormals);
    if (isCancelled(progress))
      return Error{"", "cancelled"};
    reportProgress(progress, 0.35,
                   config.geometry == GeometryFeature::Fpfh33 ? "FPFH-33" : "PFH-125");
    auto copyHistograms = [&](const auto& hist, int bins) {
      for (Eigen::Index i = 0; i < n; ++i) {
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
    };
    if (config.geometry == GeometryFeature::Fpfh33) {
      pcl::FPFHEstimationOMP<pcl::PointXYZ, pcl::Normal, pcl::FPFHSignature33> fpfh;
      fpfh.setInputCloud(xyz);
      fpfh.setInputNormals(normals);
      fpfh.setSearchMethod(tree);
      fpfh.setRadiusSearch(config.featureRadius);
      pcl::PointCloud<pcl::FPFHSignature33> hist;
      fpfh.compute(hist);
      copyHistograms(hist, 33);
    } else {
      pcl::PFHEstimation<pcl::PointXYZ, pcl::Normal, pcl::PFHSignature125> pfh;
      pfh.setInputCloud(xyz);
      pfh.setInputNormals(normals);
      pfh.setSearchMethod(tree);
      pfh.setRadiusSearch(config.featureRadius);
      pcl::PointCloud<pcl::PFHSignature125> hist;
      pfh.compute(hist);
      copyHistograms(hist, 125);
    }
  }
  if (!fm.values.allFinite())
    return Error{"", "internal error: non-finite feature values"};
  reportProgress(progress, 1.0, "Features");
  return fm;
}

}  // namespace peduncle::core
