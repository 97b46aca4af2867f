#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "peduncle/core/base/Error.h"
#include "peduncle/core/base/Progress.h"
#include "peduncle/core/cloud/LabeledCloud.h"

namespace peduncle::core {

enum class GeometryFeature { None, Fpfh33, Pfh125, FpfhMultiScale };
enum class ColourFeature { None, Hsv, CircularHue };

/// Which per-point features to compute and with which radii. Serialisable (JSON), stored in
/// every model so prediction computes exactly what training saw.
///
/// The paper's configuration is the default: HSV (3) + FPFH-33, r_N = r_I = 0.01 m: 36 floats.
struct FeatureConfig {
  /// hsv: H (degrees), S, V. hue2: cos H, sin H, S, V, so red hues near 0 and 360 degrees are
  /// neighbours.
  ColourFeature colour = ColourFeature::Hsv;
  /// fpfh: FPFH-33 at r_I; pfh: PFH-125 at r_I; fpfh-ms: FPFH-33 at r_I, 1.5 r_I and 2 r_I (99).
  GeometryFeature geometry = GeometryFeature::Fpfh33;
  /// context: where a point sits relative to the fruit, the fruit found in the cloud itself by a
  /// robust sphere fit (never from labels): height above the fruit centre along gravity and
  /// distance from its vertical axis (both over the fitted radius), the normal against up, and
  /// the point's value and hue contrast to its neighbourhood. Gravity is the sensor's +y.
  bool context = false;
  double normalRadius = 0.01;   ///< r_N, metres
  double featureRadius = 0.01;  ///< r_I, metres

  /// The --features list: "hsv" or "hue2", "fpfh", "pfh" or "fpfh-ms", "context".
  static Result<FeatureConfig> fromList(const std::string& list);
  std::string toList() const;
  std::string toJson() const;
  static Result<FeatureConfig> fromJson(const std::string& json);

  int dimension() const;
  std::vector<std::string> columnNames() const;

  bool operator==(const FeatureConfig& o) const {
    return colour == o.colour && geometry == o.geometry && context == o.context &&
           normalRadius == o.normalRadius && featureRadius == o.featureRadius;
  }
};

/// One row per point, one column per feature value.
struct FeatureMatrix {
  Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> values;
  std::vector<std::string> columns;
  /// Points whose geometry feature could not be computed from their neighbourhood (see
  /// computeFeatures); they got the defined fallback.
  std::size_t fallbackNormals = 0;
  std::size_t fallbackHistograms = 0;
  /// Context features: whether the fruit sphere fit succeeded, and what it found.
  bool fruitFound = false;
  Eigen::Vector3f fruitCentre = Eigen::Vector3f::Zero();
  float fruitRadius = 0;

  Eigen::Index rows() const { return values.rows(); }
  Eigen::Index cols() const { return values.cols(); }
};

/// Computes the features of every point, the columns in columnNames() order: colour
/// (ColourFeatures.cpp), geometry (GeometryFeatures.cpp: PCL's normals, FPFH and PFH),
/// context (ContextFeatures.cpp). Defined fallbacks, so no NaN ever reaches the SVM:
/// - normals that cannot be estimated (fewer than 3 neighbours within r_N) are replaced by the
///   unit vector towards the sensor origin;
/// - a histogram that cannot be computed (no neighbour within r_I other than the point itself,
///   or any non-finite bin) is all zeros, a value no real histogram takes (each of FPFH's three
///   11-bin blocks sums to 100, PFH's 125 bins sum to 100).
/// Cancelled (through `progress`) between the stages.
Result<FeatureMatrix> computeFeatures(const LabeledCloud& cloud, const FeatureConfig& config,
                                      Progress* progress = nullptr);

}  // namespace peduncle::core
