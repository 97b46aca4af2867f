#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <vector>

namespace peduncle::core {

using Rgb = std::array<uint8_t, 3>;

/// Where the sensor was when the cloud was captured: origin and orientation in the cloud's
/// frame (PCD VIEWPOINT, PLY camera element). Identity when the file has none.
struct SensorPose {
  Eigen::Vector3f origin = Eigen::Vector3f::Zero();
  Eigen::Quaternionf orientation = Eigen::Quaternionf::Identity();
  /// Whether the cloud has a pose at all. False for files that carry none (text clouds, PLY
  /// without a camera element, PCD whose VIEWPOINT is the format's default on an unorganized
  /// cloud): the identity above then says nothing about where a sensor was.
  bool present = false;

  /// A pose is known when it was marked present or is anything but the identity.
  bool known() const { return present || !isIdentity(); }

  bool isIdentity() const {
    return origin.isZero(0.0f) &&
           orientation.coeffs().isApprox(Eigen::Quaternionf::Identity().coeffs());
  }
};

/// A point cloud with colour, a per-point label and an optional per-point score.
///
/// Structure of arrays: positions(), colours() and labels() always have size(); scores() is
/// either empty or has size(). Labels are ids of the LabelSchema (0 unlabelled, 1 pepper,
/// 2 peduncle, 3 other plant); readers may hold foreign ids when asked not to validate.
class LabeledCloud {
 public:
  LabeledCloud() = default;

  std::size_t size() const { return m_positions.size(); }
  bool empty() const { return m_positions.empty(); }

  void reserve(std::size_t n);
  void resize(std::size_t n);
  void clear();
  /// Appends a point; keeps scores consistent (adds 0 when scores exist).
  void addPoint(const Eigen::Vector3f& position, const Rgb& colour, uint32_t label = 0);

  const std::vector<Eigen::Vector3f>& positions() const { return m_positions; }
  std::vector<Eigen::Vector3f>& positions() { return m_positions; }
  const std::vector<Rgb>& colours() const { return m_colours; }
  std::vector<Rgb>& colours() { return m_colours; }
  const std::vector<uint32_t>& labels() const { return m_labels; }
  std::vector<uint32_t>& labels() { return m_labels; }

  bool hasScores() const { return !m_scores.empty(); }
  const std::vector<float>& scores() const { return m_scores; }
  /// Sets per-point scores; the vector must have size() entries (empty clears them).
  void setScores(std::vector<float> scores);
  void clearScores() { m_scores.clear(); }

  const SensorPose& sensorPose() const { return m_sensor; }
  void setSensorPose(const SensorPose& pose) { m_sensor = pose; }

  /// Axis-aligned bounds; both zero for an empty cloud.
  Eigen::AlignedBox3f bounds() const;
  /// Number of points per label id present in the cloud.
  std::map<uint32_t, std::size_t> labelCounts() const;

 private:
  std::vector<Eigen::Vector3f> m_positions;
  std::vector<Rgb> m_colours;
  std::vector<uint32_t> m_labels;
  std::vector<float> m_scores;
  SensorPose m_sensor;
};

}  // namespace peduncle::core
