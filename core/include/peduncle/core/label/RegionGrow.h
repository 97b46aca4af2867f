#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "peduncle/core/base/Progress.h"
#include "peduncle/core/cloud/LabeledCloud.h"

namespace peduncle::core {

struct RegionGrowParams {
  float maxNormalAngleDeg = 15.0f;  ///< between a point's normal and its neighbour's (unsigned: the
                                    ///< angle of |dot|, so flipped normals do not stop growth)
  float maxColourDistance = 40.0f;  ///< Euclidean RGB distance (0..441) between neighbour and the
                                    ///< seed's colour
  float neighbourRadius = 0.01f;    ///< metres; neighbours within this radius
  std::size_t maxPoints = 0;        ///< 0 = unlimited
};

/// The labelling tool's region grow. Holds a cloud's kd-tree and its normals so that repeated
/// grows (the GUI previews one per slider change) do not rebuild them.
///
/// The grower copies what it needs (positions, colours, normals) and keeps no reference to the
/// cloud: the cloud may be edited (or destroyed) while the grower exists; grows then see the
/// geometry and colours as they were at construction. Labels are not used.
///
/// Threads: construction reads the cloud's positions, colours and sensor pose, which must not
/// change meanwhile (labels may). After construction the grower is immutable: grow() may run
/// concurrently from several threads. Copies are cheap and share the same immutable data.
///
/// Normals: points with fewer than 3 neighbours within the normal radius get estimateNormals'
/// fallback (the unit vector towards the sensor) and take part like any other point. Normals
/// passed in are normalised; a non-finite or zero one marks a point without a usable normal,
/// which is skipped: never entered by growth (as a seed it yields itself only). Points with a
/// non-finite position are likewise never entered.
class RegionGrower {
 public:
  /// An empty grower (size() 0; every grow is empty).
  RegionGrower();
  /// Normals estimated with core estimateNormals(cloud, normalRadius). `progress` (optional)
  /// gets coarse progress and is polled for cancellation between the steps; a cancelled grower
  /// is empty (cancelled() true, size() 0).
  explicit RegionGrower(const LabeledCloud& cloud, float normalRadius = 0.01f,
                        Progress* progress = nullptr);
  /// With the caller's normals, one per point (throws std::invalid_argument otherwise).
  RegionGrower(const LabeledCloud& cloud, std::vector<Eigen::Vector3f> normals,
               Progress* progress = nullptr);

  /// Breadth-first grow from `seed` (a point index); returns the indices reached, sorted, seed
  /// included. A neighbour (within params.neighbourRadius) joins when its normal is within
  /// params.maxNormalAngleDeg of the point it was reached from, ignoring sign, AND its colour is
  /// within params.maxColourDistance of the seed's colour. Points in `blocked` (optional mask of
  /// size() bools, e.g. locked classes) are never entered. Empty when `seed` is out of range or
  /// blocked; the seed alone when the radius is not positive. At most params.maxPoints points
  /// (0 = no limit), the ones reached first (breadth first from the seed).
  /// Throws std::invalid_argument when `blocked` has a size other than size().
  std::vector<uint32_t> grow(uint32_t seed, const RegionGrowParams& params,
                             const std::vector<bool>* blocked = nullptr) const;

  std::size_t size() const;
  /// True when construction was cancelled through its Progress.
  bool cancelled() const { return m_cancelled; }
  /// The normals in use (unit length, or NaN for points without a usable normal).
  const std::vector<Eigen::Vector3f>& normals() const;

 private:
  struct Data;
  void build(const LabeledCloud& cloud, std::vector<Eigen::Vector3f> normals, Progress* progress);
  std::shared_ptr<const Data> m_data;
  bool m_cancelled = false;
};

}  // namespace peduncle::core
