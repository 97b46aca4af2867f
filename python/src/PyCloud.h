#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <memory>
#include <optional>

#include "peduncle/core/cloud/LabeledCloud.h"
#include "peduncle/core/io/CloudIO.h"

namespace peduncle::python {

/// peduncle.Cloud: a point cloud as numpy arrays. `xyz` (N x 3 float32), `rgb` (N x 3 uint8),
/// `labels` (N uint32) and `scores` (N float32, or None).
///
/// A cloud read by read_cloud() (or made by core) keeps core's LabeledCloud alive and its arrays
/// are views into it: no copy on the way out, and editing an array in place edits the cloud.
/// Assigning an array replaces it (never resizes the others: the length must match). When the
/// arrays are still the views of that LabeledCloud, it goes back into core without a copy;
/// otherwise a LabeledCloud is assembled from the arrays.
class PyCloud {
 public:
  /// Takes ownership of `cloud` and views its storage.
  static PyCloud fromCore(core::LabeledCloud cloud, std::optional<core::CloudFileInfo> info = {});
  /// Copies arrays in (any dtype that converts); rgb zeros, labels zeros and no scores when absent.
  static PyCloud fromArrays(const pybind11::object& xyz, const pybind11::object& rgb,
                            const pybind11::object& labels, const pybind11::object& scores);

  std::size_t size() const { return m_size; }
  pybind11::array xyz() const { return m_xyz; }
  pybind11::array rgb() const { return m_rgb; }
  pybind11::array labels() const { return m_labels; }
  pybind11::object scores() const { return m_scores; }
  void setXyz(const pybind11::object& a);
  void setRgb(const pybind11::object& a);
  void setLabels(const pybind11::object& a);
  void setScores(const pybind11::object& a);  ///< None removes them

  const core::SensorPose& sensor() const { return m_sensor; }
  void setSensor(const core::SensorPose& pose) { m_sensor = pose; }
  /// What the file held (format, fields, dropped points, ...) as a dict; None when not read.
  pybind11::object info() const;

  /// The cloud as core sees it: the LabeledCloud behind the views when they are all still its
  /// own, else one assembled into `scratch`. Call with the GIL held; the pointer stays valid as
  /// long as this PyCloud and `scratch` do.
  const core::LabeledCloud& toCore(std::optional<core::LabeledCloud>& scratch) const;

 private:
  struct Holder {
    core::LabeledCloud cloud;
  };
  std::shared_ptr<Holder> m_holder;  ///< the LabeledCloud the views point into (may be null)
  std::optional<core::CloudFileInfo> m_info;
  core::SensorPose m_sensor;
  std::size_t m_size = 0;
  pybind11::array m_xyz, m_rgb, m_labels;
  pybind11::object m_scores = pybind11::none();
};

void bindCloud(pybind11::module_& m);

}  // namespace peduncle::python
