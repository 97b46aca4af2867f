#include "PipelineOptions.h"

#include <iostream>

#include "peduncle/core/features/UnitsCheck.h"

#include <cmath>
#include <string>
#include "peduncle/core/io/CloudIO.h"

namespace peduncle::cli {

void addScaleOption(CLI::App* sub) {
  if (sub->get_option_no_throw("--scale"))
    return;
  sub->add_option_function<double>(
         "--scale",
         [](const double& s) {
           if (!core::validInputScale(s))
             throw CLI::ValidationError("--scale", "must be a factor above 0 and at most 1e6");
           core::setDefaultInputScale(s);
         },
         "multiply the clouds' coordinates by S on reading: the factor from their units to "
         "metres, 0.001 for millimetres, 0.01 for centimetres (a manifest's per-cloud \"scale\" "
         "wins)")
      ->type_name("S");
}

CLI::Validator finiteNumber() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        try {
          std::size_t used = 0;
          const double v = std::stod(text, &used);
          if (used == text.size() && std::isfinite(v))
            return {};
        } catch (const std::exception&) {
        }
        return "must be a finite number, not '" + text + "'";
      },
      "FINITE");
}

bool warnAboutUnits(const std::string& path, const core::LabeledCloud& cloud, double radius) {
  const auto units = core::checkUnits(cloud, radius);
  if (!units.precision.empty())
    std::cerr << "peduncle: warning: " << path << ": " << units.precision << "\n";
  if (units.ok())
    return false;
  std::cerr << "peduncle: warning: " << path << ": " << units.warning << "\n";
  return true;
}

void PreprocessFlags::add(CLI::App* sub) {
  sub->add_option("--voxel", voxel, "voxel-grid leaf in metres, 0 disables (default 0.003)");
  sub->add_option("--sor", sor, "statistical outlier removal K:STD, or off (default 50:1.0)");
  addScaleOption(sub);
}

std::string PreprocessFlags::apply(core::PreprocessConfig& config) const {
  if (voxel) {
    if (*voxel < 0)
      return "--voxel must be >= 0";
    config.voxelLeaf = *voxel;
  }
  if (sor) {
    if (auto st = core::parseSorOption(*sor, config); !st.ok())
      return "--sor: " + st.error().reason;
  }
  return {};
}

void FeatureFlags::add(CLI::App* sub) {
  sub->add_option(
      "--features", features,
      "comma-separated features: hsv or hue2 (colour), fpfh, pfh or fpfh-ms (geometry), "
      "context (default hsv,fpfh)");
  sub->add_option("--rn", rn, "normal radius r_N in metres (default 0.01)");
  sub->add_option("--ri", ri, "feature influence radius r_I in metres (default 0.01)");
}

std::string FeatureFlags::apply(core::FeatureConfig& config) const {
  if (features) {
    auto parsed = core::FeatureConfig::fromList(*features);
    if (!parsed.ok())
      return "--features: " + parsed.error().reason;
    const double keepRn = config.normalRadius, keepRi = config.featureRadius;
    config = parsed.value();
    config.normalRadius = keepRn;
    config.featureRadius = keepRi;
  }
  if (rn) {
    if (!(*rn > 0))
      return "--rn must be > 0";
    config.normalRadius = *rn;
  }
  if (ri) {
    if (!(*ri > 0))
      return "--ri must be > 0";
    config.featureRadius = *ri;
  }
  return {};
}

}  // namespace peduncle::cli
