#pragma once

#include <Eigen/Core>
#include <string>

#include "peduncle/core/cloud/LabeledCloud.h"

namespace peduncle::core {

/// The camera a cloud is first shown from (the app's view, `R`, and the contact sheet).
///
/// The sensor's view when the cloud has a sensor pose and its points lie in front of it (what
/// the capturing camera saw: from the origin along the sensor's +z, its -y up). Without a pose,
/// points that lie in front of the origin (a camera frame saved without its pose) are seen from
/// the origin the same way. Otherwise a view that frames the whole cloud: looking along the cloud's
/// thinnest principal axis from the side of the cloud's origin (scanners and phones start near it),
/// up along +z (the convention of scanners, CloudCompare and photogrammetry) unless the view looks
/// along z, then -y (looking along +z, as a camera does) or +y (looking down).
struct FirstView {
  enum class Kind {
    Sensor,      ///< the file's sensor pose
    SensorAxes,  ///< camera axes at the sensor origin: the file's orientation looks away from
                 ///< the data, or the file has no pose and the points lie in front of (0,0,0)
    Framed,      ///< no pose, or the points do not lie in front of it
  };
  Kind kind = Kind::Framed;
  Eigen::Vector3f position = Eigen::Vector3f::Zero();
  Eigen::Vector3f focalPoint = Eigen::Vector3f::UnitZ();
  Eigen::Vector3f viewUp = -Eigen::Vector3f::UnitY();
  double viewAngle = 45.0;  ///< vertical, degrees
  /// Share of the points in front of the sensor pose (0 without a pose).
  double inFront = 0.0;
  /// One line for the status bar: which view it is and why.
  std::string description;
};

/// Share of `cloud`'s points in front of `pose`: positive depth along the sensor's +z and
/// within 80 degrees of it.
double shareInFrontOf(const LabeledCloud& cloud, const SensorPose& pose);

/// The first view of `cloud` for a viewport of `aspect` = width / height. A framed view fits
/// the bounding sphere of the whole cloud into the viewport at `viewAngle`.
FirstView firstViewOf(const LabeledCloud& cloud, double aspect = 1.0);

}  // namespace peduncle::core
