#include "peduncle/core/features/Features.h"

#include <pcl/features/fpfh_omp.h>
#include <pcl/features/normal_3d_omp.h>
#include <pcl/features/pfh.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/ransac.h>
#include <pcl/sample_consensus/sac_model_sphere.h>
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
    case GeometryFeature::FpfhMultiScale:
      return "fpfh-ms";
    case GeometryFeature::None:
      break;
  }
  return "none";
}

int geometryBins(GeometryFeature g) {
  switch (g) {
    case GeometryFeature::Fpfh33:
      return 33;
    case GeometryFeature::Pfh125:
      return 125;
    case GeometryFeature::FpfhMultiScale:
      return 99;
    case GeometryFeature::None:
      break;
  }
  return 0;
}

const char* colourName(ColourFeature c) {
  return c == ColourFeature::Hsv ? "hsv" : c == ColourFeature::CircularHue ? "hue2" : "none";
}

int colourColumns(ColourFeature c) {
  return c == ColourFeature::Hsv ? 3 : c == ColourFeature::CircularHue ? 4 : 0;
}

constexpr int kContextColumns = 5;
constexpr double kPi = 3.14159265358979323846;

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
  c.colour = ColourFeature::None;
  c.geometry = GeometryFeature::None;
  const char* known = " (known: hsv, hue2, fpfh, pfh, fpfh-ms, context)";
  std::stringstream in(list);
  std::string item;
  while (std::getline(in, item, ',')) {
    item.erase(0, item.find_first_not_of(" \t"));
    item.erase(item.find_last_not_of(" \t") + 1);
    if (item.empty())
      continue;
    if (item == "hsv" || item == "hue2") {
      const ColourFeature col = item == "hsv" ? ColourFeature::Hsv : ColourFeature::CircularHue;
      if (c.colour != ColourFeature::None && c.colour != col)
        return Error{"", "--features: choose one of hsv and hue2"};
      c.colour = col;
    } else if (item == "fpfh" || item == "pfh" || item == "fpfh-ms") {
      const GeometryFeature g = item == "fpfh"  ? GeometryFeature::Fpfh33
                                : item == "pfh" ? GeometryFeature::Pfh125
                                                : GeometryFeature::FpfhMultiScale;
      if (c.geometry != GeometryFeature::None && c.geometry != g)
        return Error{"", "--features: choose one of fpfh, pfh and fpfh-ms"};
      c.geometry = g;
    } else if (item == "context") {
      c.context = true;
    } else {
      return Error{"", "--features: unknown feature '" + item + "'" + known};
    }
  }
  if (c.dimension() == 0)
    return Error{"", std::string("--features: the list is empty") + known};
  return c;
}

std::string FeatureConfig::toList() const {
  std::vector<std::string> items;
  if (colour != ColourFeature::None)
    items.push_back(colourName(colour));
  if (geometry != GeometryFeature::None)
    items.push_back(geometryName(geometry));
  if (context)
    items.push_back("context");
  std::string s;
  for (const auto& i : items)
    s += (s.empty() ? "" : ",") + i;
  return s;
}

std::string FeatureConfig::toJson() const {
  nlohmann::ordered_json j;
  j["colour"] = colourName(colour);
  j["geometry"] = geometryName(geometry);
  j["context"] = context;
  j["normal_radius"] = normalRadius;
  j["feature_radius"] = featureRadius;
  return j.dump();
}

Result<FeatureConfig> FeatureConfig::fromJson(const std::string& text) {
  try {
    const auto j = nlohmann::json::parse(text);
    FeatureConfig c;
    // Models written before the colour encodings existed store "hsv": true/false.
    const std::string col = j.contains("colour")      ? j.at("colour").get<std::string>()
                            : j.at("hsv").get<bool>() ? "hsv"
                                                      : "none";
    if (col == "hsv")
      c.colour = ColourFeature::Hsv;
    else if (col == "hue2")
      c.colour = ColourFeature::CircularHue;
    else if (col == "none")
      c.colour = ColourFeature::None;
    else
      return Error{"", "unknown colour feature '" + col + "'"};
    const std::string g = j.at("geometry").get<std::string>();
    if (g == "fpfh")
      c.geometry = GeometryFeature::Fpfh33;
    else if (g == "pfh")
      c.geometry = GeometryFeature::Pfh125;
    else if (g == "fpfh-ms")
      c.geometry = GeometryFeature::FpfhMultiScale;
    else if (g == "none")
      c.geometry = GeometryFeature::None;
    else
      return Error{"", "unknown geometry feature '" + g + "'"};
    c.context = j.value("context", false);
    c.normalRadius = j.at("normal_radius").get<double>();
    c.featureRadius = j.at("feature_radius").get<double>();
    if (!(c.normalRadius > 0) || !(c.featureRadius > 0))
      return Error{"", "feature radii must be positive"};
    if (c.dimension() == 0)
      return Error{"", "no features selected"};
    return c;
  } catch (const std::exception& e) {
    return Error{"", std::string("bad feature configuration: ") + e.what()};
  }
}

int FeatureConfig::dimension() const {
  return colourColumns(colour) + geometryBins(geometry) + (context ? kContextColumns : 0);
}

std::vector<std::string> FeatureConfig::columnNames() const {
  std::vector<std::string> names;
  if (colour == ColourFeature::Hsv)
    names.insert(names.end(), {"h", "s", "v"});
  if (colour == ColourFeature::CircularHue)
    names.insert(names.end(), {"cos_h", "sin_h", "s", "v"});
  if (geometry == GeometryFeature::FpfhMultiScale) {
    for (const char* scale : {"fpfh_r1", "fpfh_r15", "fpfh_r2"})
      for (int b = 0; b < 33; ++b)
        names.push_back(std::string(scale) + "_" + std::to_string(b));
  } else {
    for (int b = 0; b < geometryBins(geometry); ++b)
      names.push_back(std::string(geometryName(geometry)) + "_" + std::to_string(b));
  }
  if (context)
    names.insert(names.end(), {"ctx_height", "ctx_axis_distance", "ctx_normal_up",
                               "ctx_value_contrast", "ctx_hue_contrast"});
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

bool fitFruitSphere(const LabeledCloud& cloud, Eigen::Vector3f& centre, float& radius) {
  centre = Eigen::Vector3f::Zero();
  for (const auto& p : cloud.positions())
    centre += p;
  centre /= static_cast<float>(std::max<std::size_t>(1, cloud.size()));
  radius = 0.04f;
  if (cloud.size() < 50)
    return false;
  auto xyz = toPcl(cloud);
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
  std::vector<Eigen::Vector3f> hsv(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i)
    hsv[static_cast<std::size_t>(i)] = rgbToHsv(cloud.colours()[static_cast<std::size_t>(i)]);
  if (config.colour == ColourFeature::Hsv) {
    for (Eigen::Index i = 0; i < n; ++i)
      fm.values.row(i).head<3>() = hsv[static_cast<std::size_t>(i)];
    col = 3;
  } else if (config.colour == ColourFeature::CircularHue) {
    for (Eigen::Index i = 0; i < n; ++i) {
      const auto& c = hsv[static_cast<std::size_t>(i)];
      const double h = c[0] * kPi / 180.0;
      fm.values(i, 0) = static_cast<float>(std::cos(h));
      fm.values(i, 1) = static_cast<float>(std::sin(h));
      fm.values(i, 2) = c[1];
      fm.values(i, 3) = c[2];
    }
    col = 4;
  }
  if (config.geometry == GeometryFeature::None && !config.context) {
    reportProgress(progress, 1.0, "Features");
    return fm;
  }
  reportProgress(progress, 0.05, "Normals");
  auto xyz = toPcl(cloud);
  auto tree = pcl::make_shared<pcl::search::KdTree<pcl::PointXYZ>>();
  tree->setInputCloud(xyz);
  auto normals =
      normalsFor(xyz, tree, cloud.sensorPose().origin, config.normalRadius, fm.fallbackNormals);
  if (isCancelled(progress))
    return Error{"", "cancelled"};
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
    col += bins;
  };
  auto fpfhAt = [&](double radius) {
    pcl::FPFHEstimationOMP<pcl::PointXYZ, pcl::Normal, pcl::FPFHSignature33> fpfh;
    fpfh.setInputCloud(xyz);
    fpfh.setInputNormals(normals);
    fpfh.setSearchMethod(tree);
    fpfh.setRadiusSearch(radius);
    pcl::PointCloud<pcl::FPFHSignature33> hist;
    fpfh.compute(hist);
    copyHistograms(hist, 33);
  };
  switch (config.geometry) {
    case GeometryFeature::Fpfh33:
      reportProgress(progress, 0.35, "FPFH-33");
      fpfhAt(config.featureRadius);
      break;
    case GeometryFeature::FpfhMultiScale:
      for (double scale : {1.0, 1.5, 2.0}) {
        reportProgress(progress, 0.2 + 0.2 * scale, "FPFH-33 at " + std::to_string(scale) + " r_I");
        fpfhAt(scale * config.featureRadius);
        if (isCancelled(progress))
          return Error{"", "cancelled"};
      }
      break;
    case GeometryFeature::Pfh125: {
      reportProgress(progress, 0.35, "PFH-125");
      pcl::PFHEstimation<pcl::PointXYZ, pcl::Normal, pcl::PFHSignature125> pfh;
      pfh.setInputCloud(xyz);
      pfh.setInputNormals(normals);
      pfh.setSearchMethod(tree);
      pfh.setRadiusSearch(config.featureRadius);
      pcl::PointCloud<pcl::PFHSignature125> hist;
      pfh.compute(hist);
      copyHistograms(hist, 125);
      break;
    }
    case GeometryFeature::None:
      break;
  }
  if (config.context) {
    reportProgress(progress, 0.85, "Context");
    Eigen::Vector3f centre;
    float radius;
    fm.fruitFound = fitFruitSphere(cloud, centre, radius);
    fm.fruitCentre = centre;
    fm.fruitRadius = radius;
    const Eigen::Vector3f up(0.0f, -1.0f, 0.0f);  // gravity along the sensor's +y
    const float contrastRadius = 0.015f;
#pragma omp parallel for schedule(dynamic, 256)
    for (Eigen::Index i = 0; i < n; ++i) {
      const auto k = static_cast<std::size_t>(i);
      const Eigen::Vector3f d = cloud.positions()[k] - centre;
      const float height = d.dot(up);
      const Eigen::Vector3f horizontal = d - height * up;
      pcl::Indices near;
      std::vector<float> dist2;
      tree->radiusSearch(static_cast<pcl::index_t>(i), contrastRadius, near, dist2);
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
      fm.values(i, col + 2) = (*normals)[k].getNormalVector3fMap().dot(up);
      fm.values(i, col + 3) = static_cast<float>(own[2] - v / count);
      fm.values(i, col + 4) = static_cast<float>(hueDiff);
    }
    col += kContextColumns;
  }
  if (!fm.values.allFinite())
    return Error{"", "internal error: non-finite feature values"};
  reportProgress(progress, 1.0, "Features");
  return fm;
}

}  // namespace peduncle::core
