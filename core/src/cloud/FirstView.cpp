#include "peduncle/core/cloud/FirstView.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>

namespace peduncle::core {

namespace {

constexpr double kInFrontNeeded = 0.95;      // share of points in front of a pose to use it
constexpr double kConeTangent = 5.6713;      // tan(80 degrees)
constexpr std::size_t kMaxSampled = 200000;  // points looked at (an even stride beyond)
constexpr double kFramedAngle = 30.0;
constexpr double kPi = 3.14159265358979323846;
constexpr double kSensorAngle = 45.0;  // about a RealSense/Kinect vertical field of view

std::size_t strideFor(std::size_t n) {
  return std::max<std::size_t>(1, (n + kMaxSampled - 1) / kMaxSampled);
}

FirstView sensorView(const LabeledCloud& cloud, const Eigen::Vector3f& origin,
                     const Eigen::Matrix3f& r) {
  FirstView v;
  const Eigen::Vector3f direction = r * Eigen::Vector3f::UnitZ();
  const float depth = std::max(1e-3f, (cloud.bounds().center() - origin).dot(direction));
  v.position = origin;
  v.focalPoint = origin + depth * direction;
  v.viewUp = r * -Eigen::Vector3f::UnitY();
  v.viewAngle = kSensorAngle;
  return v;
}

std::string percent(double share) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.0f%%", 100.0 * share);
  return buf;
}

}  // namespace

double shareInFrontOf(const LabeledCloud& cloud, const SensorPose& pose) {
  if (cloud.empty())
    return 0.0;
  const Eigen::Matrix3f toSensor = pose.orientation.toRotationMatrix().transpose();
  const std::size_t stride = strideFor(cloud.size());
  std::size_t seen = 0, front = 0;
  for (std::size_t i = 0; i < cloud.size(); i += stride) {
    const Eigen::Vector3f p = toSensor * (cloud.positions()[i] - pose.origin);
    ++seen;
    if (p.z() > 0.0f && std::hypot(p.x(), p.y()) < kConeTangent * p.z())
      ++front;
  }
  return double(front) / double(seen);
}

FirstView firstViewOf(const LabeledCloud& cloud, double aspect) {
  const SensorPose& pose = cloud.sensorPose();
  double inFront = 0.0;
  if (pose.known() && !cloud.empty()) {
    inFront = shareInFrontOf(cloud, pose);
    if (inFront >= kInFrontNeeded) {
      FirstView v = sensorView(cloud, pose.origin, pose.orientation.toRotationMatrix());
      v.kind = FirstView::Kind::Sensor;
      v.inFront = inFront;
      v.description = "Sensor view: the file's sensor pose";
      return v;
    }
    SensorPose axes;
    axes.origin = pose.origin;
    if (!pose.orientation.coeffs().isApprox(axes.orientation.coeffs()) &&
        shareInFrontOf(cloud, axes) >= kInFrontNeeded) {
      FirstView v = sensorView(cloud, pose.origin, Eigen::Matrix3f::Identity());
      v.kind = FirstView::Kind::SensorAxes;
      v.inFront = inFront;
      v.description =
          "Sensor view: camera axes at the file's sensor origin (its orientation looks away "
          "from the data)";
      return v;
    }
  }

  if (!pose.known() && !cloud.empty()) {
    // No pose, but the points sit in front of the origin as in a camera's own frame (our
    // generated scans, clouds converted from depth images): look from the origin as that
    // camera did. A cloud elsewhere (a scanner's or phone's world frame) is framed below.
    const double inFrontOfOrigin = shareInFrontOf(cloud, SensorPose{});
    if (inFrontOfOrigin >= kInFrontNeeded) {
      FirstView v = sensorView(cloud, Eigen::Vector3f::Zero(), Eigen::Matrix3f::Identity());
      v.kind = FirstView::Kind::SensorAxes;
      v.inFront = inFrontOfOrigin;
      v.description =
          "Camera view from the origin: the file has no sensor pose, but its points lie in "
          "front of the origin as in a camera's frame";
      return v;
    }
  }

  FirstView v;
  v.kind = FirstView::Kind::Framed;
  v.inFront = inFront;
  v.viewAngle = kFramedAngle;
  v.description = !pose.known() ? "Framed view: the file has no sensor pose"
                                : "Framed view: only " + percent(inFront) +
                                      " of the points lie in front of the file's sensor pose";
  if (cloud.empty())
    return v;

  // Principal axes of the points (an even sample of at most kMaxSampled).
  const std::size_t stride = strideFor(cloud.size());
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  std::size_t n = 0;
  for (std::size_t i = 0; i < cloud.size(); i += stride, ++n)
    mean += cloud.positions()[i].cast<double>();
  mean /= double(n);
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < cloud.size(); i += stride) {
    const Eigen::Vector3d d = cloud.positions()[i].cast<double>() - mean;
    cov += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov / double(n));
  const Eigen::Vector3d lambda = eig.eigenvalues();  // ascending
  const Eigen::Matrix3d axes = eig.eigenvectors();
  Eigen::Vector3d d = axes.col(0);  // the thinnest axis: look at the broad side

  const Eigen::AlignedBox3f box = cloud.bounds();
  const Eigen::Vector3f centre = box.center();
  const float radius = std::max(1e-6f, 0.5f * box.diagonal().norm());
  Eigen::AlignedBox3f around = box;
  around.extend(box.min() - 0.1f * box.diagonal());
  around.extend(box.max() + 0.1f * box.diagonal());
  const bool originOutside = !around.contains(Eigen::Vector3f::Zero());
  if (originOutside) {
    const Eigen::Vector3d fromOrigin = mean.normalized();
    // Without a clear thinnest axis (a stalk, a blob), look from the origin's side within the
    // plane of the two thinnest axes.
    if (lambda(1) < 1.5 * lambda(0)) {
      Eigen::Vector3d inPlane =
          axes.col(0) * axes.col(0).dot(fromOrigin) + axes.col(1) * axes.col(1).dot(fromOrigin);
      if (inPlane.norm() > 0.1)
        d = inPlane.normalized();
    }
    if (d.dot(fromOrigin) < 0)
      d = -d;
  } else if (std::abs(d.z()) >= std::max(std::abs(d.x()), std::abs(d.y()))) {
    if (d.z() > 0)  // a flat cloud around the origin: look down on it
      d = -d;
  } else if ((std::abs(d.x()) >= std::abs(d.y()) ? d.x() : d.y()) < 0) {
    d = -d;
  }
  const Eigen::Vector3f dir = d.cast<float>();
  Eigen::Vector3f up = Eigen::Vector3f::UnitZ();
  if (dir.z() > 0.7f)
    up = -Eigen::Vector3f::UnitY();
  else if (dir.z() < -0.7f)
    up = Eigen::Vector3f::UnitY();
  up = (up - up.dot(dir) * dir).normalized();

  const double halfVertical = 0.5 * kFramedAngle * kPi / 180.0;
  const double halfHorizontal = std::atan(std::tan(halfVertical) * std::max(0.1, aspect));
  const double half = std::min(halfVertical, halfHorizontal);
  const float distance = static_cast<float>(radius / std::sin(half));
  v.focalPoint = centre;
  v.position = centre - distance * dir;
  v.viewUp = up;
  return v;
}

}  // namespace peduncle::core
