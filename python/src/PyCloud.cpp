#include "PyCloud.h"

#include <pybind11/stl.h>

#include <cstring>
#include <string>

#include "Errors.h"
#include "ProgressBridge.h"
#include "peduncle/core/io/LabelsInPlace.h"

namespace py = pybind11;

namespace peduncle::python {

namespace {

template <typename T>
py::array_t<T, py::array::c_style | py::array::forcecast> asArray(const py::object& a,
                                                                  const char* what) {
  auto arr = py::array_t<T, py::array::c_style | py::array::forcecast>::ensure(a);
  if (!arr)
    throw py::type_error(std::string(what) + ": expected an array of numbers");
  return arr;
}

/// An (n, cols) or (n,) array of T, converted (a copy) when it is another dtype or layout.
template <typename T>
py::array_t<T, py::array::c_style | py::array::forcecast> shaped(const py::object& a,
                                                                 const char* what, std::size_t n,
                                                                 int cols) {
  auto arr = asArray<T>(a, what);
  const bool ok = cols == 0
                      ? (arr.ndim() == 1 && std::size_t(arr.shape(0)) == n)
                      : (arr.ndim() == 2 && std::size_t(arr.shape(0)) == n && arr.shape(1) == cols);
  if (!ok) {
    std::string want = cols == 0 ? "(" + std::to_string(n) + ",)"
                                 : "(" + std::to_string(n) + ", " + std::to_string(cols) + ")";
    std::string got = "(";
    for (py::ssize_t d = 0; d < arr.ndim(); ++d)
      got += (d ? ", " : "") + std::to_string(arr.shape(d));
    got += arr.ndim() == 1 ? ",)" : ")";
    throw py::value_error(std::string(what) + ": expected shape " + want + ", got " + got);
  }
  return arr;
}

/// A view of `count` x `cols` values of T at `data`, kept alive by `base`.
template <typename T>
py::array view(const T* data, std::size_t count, int cols, const py::object& base) {
  if (cols == 0)
    return py::array_t<T>({py::ssize_t(count)}, {py::ssize_t(sizeof(T))}, data, base);
  return py::array_t<T>({py::ssize_t(count), py::ssize_t(cols)},
                        {py::ssize_t(sizeof(T) * cols), py::ssize_t(sizeof(T))}, data, base);
}

}  // namespace

PyCloud PyCloud::fromCore(core::LabeledCloud cloud, std::optional<core::CloudFileInfo> info) {
  static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float), "positions are packed xyz");
  static_assert(sizeof(core::Rgb) == 3, "colours are packed rgb");
  PyCloud out;
  out.m_holder = std::make_shared<Holder>();
  out.m_holder->cloud = std::move(cloud);
  out.m_info = std::move(info);
  const core::LabeledCloud& c = out.m_holder->cloud;
  out.m_size = c.size();
  out.m_sensor = c.sensorPose();
  // One capsule owns a reference to the holder; every view keeps the capsule alive.
  auto* keep = new std::shared_ptr<Holder>(out.m_holder);
  py::capsule base(keep, [](void* p) { delete static_cast<std::shared_ptr<Holder>*>(p); });
  const std::size_t n = c.size();
  out.m_xyz =
      view<float>(c.positions().empty() ? nullptr : c.positions().front().data(), n, 3, base);
  out.m_rgb = view<uint8_t>(c.colours().empty() ? nullptr : c.colours().front().data(), n, 3, base);
  out.m_labels = view<uint32_t>(c.labels().data(), n, 0, base);
  if (c.hasScores())
    out.m_scores = view<float>(c.scores().data(), n, 0, base);
  return out;
}

PyCloud PyCloud::fromArrays(const py::object& xyz, const py::object& rgb, const py::object& labels,
                            const py::object& scores) {
  auto p = asArray<float>(xyz, "xyz");
  if (p.ndim() != 2 || p.shape(1) != 3)
    throw py::value_error("xyz: expected shape (N, 3)");
  const auto n = std::size_t(p.shape(0));
  PyCloud out;
  out.m_size = n;
  out.m_xyz = p.attr("copy")();
  out.m_rgb = rgb.is_none() ? py::array(py::array_t<uint8_t>({py::ssize_t(n), py::ssize_t(3)}))
                            : py::array(shaped<uint8_t>(rgb, "rgb", n, 3).attr("copy")());
  if (rgb.is_none())
    std::memset(out.m_rgb.mutable_data(), 0, n * 3);
  out.m_labels = labels.is_none()
                     ? py::array(py::array_t<uint32_t>(py::ssize_t(n)))
                     : py::array(shaped<uint32_t>(labels, "labels", n, 0).attr("copy")());
  if (labels.is_none())
    std::memset(out.m_labels.mutable_data(), 0, n * sizeof(uint32_t));
  if (!scores.is_none())
    out.m_scores = shaped<float>(scores, "scores", n, 0).attr("copy")();
  return out;
}

void PyCloud::setXyz(const py::object& a) {
  m_xyz = shaped<float>(a, "xyz", m_size, 3);
}
void PyCloud::setRgb(const py::object& a) {
  m_rgb = shaped<uint8_t>(a, "rgb", m_size, 3);
}
void PyCloud::setLabels(const py::object& a) {
  m_labels = shaped<uint32_t>(a, "labels", m_size, 0);
}
void PyCloud::setScores(const py::object& a) {
  m_scores = a.is_none() ? py::none() : py::object(shaped<float>(a, "scores", m_size, 0));
}

py::object PyCloud::info() const {
  if (!m_info)
    return py::none();
  const core::CloudFileInfo& i = *m_info;
  py::dict d;
  d["format"] = core::formatName(i.format);
  d["encoding"] = i.encoding;
  d["fields"] = i.fields;
  d["points_in_file"] = i.pointsInFile;
  d["dropped"] = i.dropped;
  d["width"] = i.width;
  d["height"] = i.height;
  d["label_field"] = i.labelField;
  d["has_colour"] = i.hasColour;
  d["has_scores"] = i.hasScores;
  d["has_sensor_pose"] = i.hasSensorPose;
  return std::move(d);
}

const core::LabeledCloud& PyCloud::toCore(std::optional<core::LabeledCloud>& scratch) const {
  if (m_holder) {
    const core::LabeledCloud& c = m_holder->cloud;
    auto same = [](const py::array& a, const void* p) { return a.data() == p; };
    const bool scoresSame =
        m_scores.is_none()
            ? !c.hasScores()
            : c.hasScores() && same(py::reinterpret_borrow<py::array>(m_scores), c.scores().data());
    const bool poseSame = m_sensor.origin == c.sensorPose().origin &&
                          m_sensor.orientation.coeffs() == c.sensorPose().orientation.coeffs();
    if (c.size() == m_size &&
        (m_size == 0 || (same(m_xyz, c.positions().data()) && same(m_rgb, c.colours().data()) &&
                         same(m_labels, c.labels().data()))) &&
        scoresSame && poseSame)
      return c;
  }
  core::LabeledCloud& c = scratch.emplace();
  c.resize(m_size);
  if (m_size > 0) {
    std::memcpy(static_cast<void*>(c.positions().data()), m_xyz.data(), m_size * 3 * sizeof(float));
    std::memcpy(c.colours().data(), m_rgb.data(), m_size * 3);
    std::memcpy(c.labels().data(), m_labels.data(), m_size * sizeof(uint32_t));
  }
  if (!m_scores.is_none()) {
    auto s = py::reinterpret_borrow<py::array>(m_scores);
    const auto* f = static_cast<const float*>(s.data());
    c.setScores(std::vector<float>(f, f + m_size));
  }
  c.setSensorPose(m_sensor);
  return c;
}

void bindCloud(py::module_& m) {
  py::class_<PyCloud>(m, "Cloud", R"doc(
A point cloud as numpy arrays: xyz (N x 3 float32, metres), rgb (N x 3 uint8), labels (N uint32:
0 unlabelled, 1 pepper, 2 peduncle, 3 other plant) and scores (N float32 or None).

Clouds from read_cloud() are views into the loaded data (no copy); editing an array in place edits
the cloud. Assigning replaces an array, which must keep the cloud's length.)doc")
      .def(py::init(&PyCloud::fromArrays), py::arg("xyz"), py::arg("rgb") = py::none(),
           py::arg("labels") = py::none(), py::arg("scores") = py::none(),
           "A cloud from arrays (copied in): xyz (N, 3); rgb (N, 3) uint8; labels (N,); scores "
           "(N,).")
      .def("__len__", &PyCloud::size)
      .def_property("xyz", &PyCloud::xyz, &PyCloud::setXyz, "positions, (N, 3) float32, metres")
      .def_property("rgb", &PyCloud::rgb, &PyCloud::setRgb, "colours, (N, 3) uint8")
      .def_property("labels", &PyCloud::labels, &PyCloud::setLabels, "label ids, (N,) uint32")
      .def_property("scores", &PyCloud::scores, &PyCloud::setScores,
                    "detector scores, (N,) float32, or None")
      .def_property(
          "sensor_origin",
          [](const PyCloud& c) {
            const auto& o = c.sensor().origin;
            return py::make_tuple(o.x(), o.y(), o.z());
          },
          [](PyCloud& c, const std::array<float, 3>& o) {
            core::SensorPose p = c.sensor();
            p.origin = Eigen::Vector3f(o[0], o[1], o[2]);
            p.present = true;
            c.setSensor(p);
          },
          "the sensor's position in the cloud's frame (PCD VIEWPOINT, PLY camera)")
      .def_property(
          "sensor_orientation",
          [](const PyCloud& c) {
            const auto& q = c.sensor().orientation;
            return py::make_tuple(q.w(), q.x(), q.y(), q.z());
          },
          [](PyCloud& c, const std::array<float, 4>& q) {
            core::SensorPose p = c.sensor();
            p.orientation = Eigen::Quaternionf(q[0], q[1], q[2], q[3]).normalized();
            p.present = true;
            c.setSensor(p);
          },
          "the sensor's orientation as a quaternion (w, x, y, z)")
      .def_property_readonly("info", &PyCloud::info,
                             "what the file held (format, encoding, fields, dropped, ...), or None")
      .def("__repr__", [](const PyCloud& c) {
        return "<peduncle.Cloud " + std::to_string(c.size()) + " points" +
               (c.scores().is_none() ? "" : ", scored") + ">";
      });

  m.def(
      "read_cloud",
      [](const std::string& path, bool validateLabels, const py::object& progress) {
        ProgressBridge bridge(progress);
        core::ReadOptions options;
        options.validateLabels = validateLabels;
        std::optional<core::Result<core::LoadedCloud>> result;
        {
          py::gil_scoped_release release;
          result.emplace(core::readCloud(path, options, bridge.get()));
        }
        bridge.rethrow();
        core::LoadedCloud loaded = take(std::move(*result));
        return PyCloud::fromCore(std::move(loaded.cloud), std::move(loaded.info));
      },
      py::arg("path"), py::arg("validate_labels") = true, py::arg("progress") = py::none(),
      R"doc(Reads a PLY, PCD or text cloud. Raises peduncle.Error (with .file and .reason) when the
file is missing, damaged or holds label ids outside the schema (validate_labels=False keeps them).)doc");

  m.def(
      "write_cloud",
      [](const std::string& path, const PyCloud& cloud, bool ascii, bool writeScores) {
        std::optional<core::LabeledCloud> scratch;
        const core::LabeledCloud& c = cloud.toCore(scratch);
        core::WriteOptions options;
        options.ascii = ascii;
        options.writeScores = writeScores;
        core::Status status;
        {
          py::gil_scoped_release release;
          status = core::writeCloud(path, c, options);
        }
        check(status);
      },
      py::arg("path"), py::arg("cloud"), py::arg("ascii") = false, py::arg("write_scores") = true,
      "Writes a PLY, PCD or text cloud (format from the extension), atomically.");

  m.def(
      "write_labels_in_place",
      [](const std::string& path, const PyCloud& cloud) {
        std::optional<core::LabeledCloud> scratch;
        const core::LabeledCloud& c = cloud.toCore(scratch);
        core::Status status;
        {
          py::gil_scoped_release release;
          status = core::writeLabelsInPlace(path, c);
        }
        check(status);
      },
      py::arg("path"), py::arg("cloud"),
      R"doc(Writes the cloud's labels back into the PLY or PCD file it was read from, changing only
the label field (its name and type kept; every other field, element and byte stays). Raises
peduncle.Error when the file changed since it was read or cannot hold the labels.)doc");
}

}  // namespace peduncle::python
