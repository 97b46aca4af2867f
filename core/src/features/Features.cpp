#include "peduncle/core/features/Features.h"

#include <nlohmann/json.hpp>
#include <sstream>

#include "features/FeatureBlocks.h"

namespace peduncle::core {

using detail::kContextColumns;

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

}  // namespace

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
        return Error{"", "choose one of hsv and hue2", ErrorKind::Invalid};
      c.colour = col;
    } else if (item == "fpfh" || item == "pfh" || item == "fpfh-ms") {
      const GeometryFeature g = item == "fpfh"  ? GeometryFeature::Fpfh33
                                : item == "pfh" ? GeometryFeature::Pfh125
                                                : GeometryFeature::FpfhMultiScale;
      if (c.geometry != GeometryFeature::None && c.geometry != g)
        return Error{"", "choose one of fpfh, pfh and fpfh-ms", ErrorKind::Invalid};
      c.geometry = g;
    } else if (item == "context") {
      c.context = true;
    } else {
      return Error{"", "unknown feature '" + item + "'" + known, ErrorKind::Invalid};
    }
  }
  if (c.dimension() == 0)
    return Error{"", std::string("the feature list is empty") + known, ErrorKind::Invalid};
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
      return Error{"", "unknown colour feature '" + col + "'", ErrorKind::Format};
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
      return Error{"", "unknown geometry feature '" + g + "'", ErrorKind::Format};
    c.context = j.value("context", false);
    c.normalRadius = j.at("normal_radius").get<double>();
    c.featureRadius = j.at("feature_radius").get<double>();
    if (!(c.normalRadius > 0) || !(c.featureRadius > 0))
      return Error{"", "feature radii must be positive", ErrorKind::Format};
    if (c.dimension() == 0)
      return Error{"", "no features selected", ErrorKind::Invalid};
    return c;
  } catch (const std::exception& e) {
    return Error{"", std::string("bad feature configuration: ") + e.what(), ErrorKind::Format};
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

Result<FeatureMatrix> computeFeatures(const LabeledCloud& cloud, const FeatureConfig& config,
                                      Progress* progress) {
  if (cloud.empty())
    return Error{"", "the cloud has no points", ErrorKind::Invalid};
  if (config.dimension() == 0)
    return Error{"", "no features selected", ErrorKind::Invalid};
  FeatureMatrix fm;
  fm.values.resize(static_cast<Eigen::Index>(cloud.size()), config.dimension());
  fm.columns = config.columnNames();
  int col = 0;
  const auto hsv = detail::pointHsv(cloud);
  detail::writeColourColumns(config.colour, hsv, fm, col);
  if (config.geometry == GeometryFeature::None && !config.context) {
    reportProgress(progress, 1.0, "Features");
    return fm;
  }
  reportProgress(progress, 0.05, "Normals");
  // The histograms search at the normals' radius (the paper's r_N = r_I): share that search.
  const bool share =
      config.geometry != GeometryFeature::None && config.featureRadius == config.normalRadius;
  const auto neighbourhood =
      detail::pclNeighbourhood(cloud, config.normalRadius, fm.fallbackNormals, share);
  if (isCancelled(progress))
    return Error::cancelled();
  if (Status st = detail::writeGeometryColumns(config.geometry, neighbourhood, config.featureRadius,
                                               fm, col, progress);
      !st.ok())
    return st.error();
  if (config.context) {
    reportProgress(progress, 0.85, "Context");
    detail::writeContextColumns(cloud, hsv, neighbourhood, fm, col);
  }
  if (!fm.values.allFinite())
    return Error{"", "internal error: non-finite feature values", ErrorKind::Internal};
  reportProgress(progress, 1.0, "Features");
  return fm;
}

}  // namespace peduncle::core
