#pragma once

#include <string>

#include "peduncle/core/cloud/LabeledCloud.h"

namespace peduncle::core {

/// Whether a cloud's coordinates look like metres, as every radius of the pipeline is.
///
/// The median distance from a point to its nearest neighbour is compared with the radius: in a
/// cloud in metres a 1 cm radius holds neighbours, in one in millimetres or centimetres the
/// spacing is larger than it. The units are then guessed from the spacing (close-range scans
/// have a few millimetres between points) and the bounding box.
struct UnitsCheck {
  double medianSpacing = 0.0;  ///< in the file's units
  double diagonal = 0.0;       ///< bounding-box diagonal, in the file's units
  double radius = 0.0;         ///< the radius compared, metres
  /// 0.001 (millimetres), 0.01 (centimetres), or 0 when no scale is suggested.
  double suggestedScale = 0.0;
  std::string units;    ///< "millimetres", "centimetres" or "" (no guess)
  std::string warning;  ///< empty when the units look like metres
  bool ok() const { return warning.empty(); }
  /// Non-empty when the points lie so far from the origin (over 1 km) that 32-bit float
  /// coordinates step by a share of a millimetre or more there (a georeferenced scan without
  /// its shift): features and poses lose precision. Independent of `warning`.
  std::string precision;
};

/// Looks at up to 2,000 points spread over the cloud (their nearest neighbours among all
/// points, or among an even sample of 300,000 in larger clouds). `radius` is the largest radius
/// the pipeline will use (r_N, r_I; the paper's 0.01 m by default).
UnitsCheck checkUnits(const LabeledCloud& cloud, double radius = 0.01);

}  // namespace peduncle::core
