#include "Pipeline.h"

#include <pybind11/stl.h>

#include <cmath>
#include <optional>

#include "Arrays.h"
#include "Errors.h"
#include "ProgressBridge.h"
#include "peduncle/core/detector/NamedConfig.h"
#include "peduncle/core/features/Preprocess.h"

namespace py = pybind11;

namespace peduncle::python {

namespace {

const char* colourName(core::ColourFeature c) {
  switch (c) {
    case core::ColourFeature::Hsv:
      return "hsv";
    case core::ColourFeature::CircularHue:
      return "hue2";
    case core::ColourFeature::None:
      break;
  }
  return "none";
}
const char* geometryName(core::GeometryFeature g) {
  switch (g) {
    case core::GeometryFeature::Fpfh33:
      return "fpfh";
    case core::GeometryFeature::Pfh125:
      return "pfh";
    case core::GeometryFeature::FpfhMultiScale:
      return "fpfh-ms";
    case core::GeometryFeature::None:
      break;
  }
  return "none";
}

core::FeatureConfig featureConfigFromList(const std::string& list, double normalRadius,
                                          double featureRadius) {
  core::FeatureConfig c = take(core::FeatureConfig::fromList(list));
  c.normalRadius = normalRadius;
  c.featureRadius = featureRadius;
  return c;
}

/// The scores and labels of labelled points; NaN scores (points the model's preprocessing
/// removed) are left out.
core::LabelledScores labelledScores(const py::object& scores, const py::object& labels,
                                    uint32_t positive) {
  auto s = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(scores);
  auto l = py::array_t<uint32_t, py::array::c_style | py::array::forcecast>::ensure(labels);
  if (!s || !l || s.ndim() != 1 || l.ndim() != 1 || s.shape(0) != l.shape(0))
    throw py::value_error("scores and labels: expected two 1-D arrays of the same length");
  std::vector<float> sv;
  std::vector<uint32_t> lv;
  sv.reserve(std::size_t(s.shape(0)));
  lv.reserve(std::size_t(s.shape(0)));
  for (py::ssize_t i = 0; i < s.shape(0); ++i)
    if (std::isfinite(s.at(i))) {
      sv.push_back(s.at(i));
      lv.push_back(l.at(i));
    }
  core::LabelledScores out;
  out.append(sv, lv, positive);
  return out;
}

}  // namespace

py::dict summaryDict(const core::EvaluationSummary& s) {
  py::dict d;
  d["auc_pr"] = s.curve.aucPr;
  d["average_precision"] = s.curve.averagePrecision;
  d["points"] = s.points;
  d["positives"] = s.positives;
  d["best_f1"] = s.curve.bestF1;
  d["threshold_at_best_f1"] = s.curve.thresholdAtBestF1;
  return d;
}

PyCloud preparedToPython(core::PreparedCloud&& prepared) {
  return PyCloud::fromCore(std::move(prepared.cloud), std::move(prepared.info));
}

void bindPipeline(py::module_& m) {
  py::class_<core::FeatureConfig>(m, "FeatureConfig", R"doc(
Which per-point features to compute: colour ("hsv", "hue2" or "none"), geometry ("fpfh", "pfh",
"fpfh-ms" or "none"), context (bool), normal_radius and feature_radius (metres). Built from the
--features list of the command line: FeatureConfig("hsv,fpfh") is the paper's (36 values).)doc")
      .def(py::init(&featureConfigFromList), py::arg("features") = "hsv,fpfh",
           py::arg("normal_radius") = 0.01, py::arg("feature_radius") = 0.01)
      .def_property_readonly("colour",
                             [](const core::FeatureConfig& c) { return colourName(c.colour); })
      .def_property_readonly("geometry",
                             [](const core::FeatureConfig& c) { return geometryName(c.geometry); })
      .def_readwrite("context", &core::FeatureConfig::context)
      .def_readwrite("normal_radius", &core::FeatureConfig::normalRadius)
      .def_readwrite("feature_radius", &core::FeatureConfig::featureRadius)
      .def_property_readonly("dimension", &core::FeatureConfig::dimension)
      .def_property_readonly("columns", &core::FeatureConfig::columnNames)
      .def("to_list", &core::FeatureConfig::toList)
      .def("__eq__",
           [](const core::FeatureConfig& a, const core::FeatureConfig& b) { return a == b; })
      .def("__repr__", [](const core::FeatureConfig& c) {
        return "FeatureConfig('" + c.toList() +
               "', normal_radius=" + py::repr(py::float_(c.normalRadius)).cast<std::string>() +
               ", feature_radius=" + py::repr(py::float_(c.featureRadius)).cast<std::string>() +
               ")";
      });
  py::implicitly_convertible<py::str, core::FeatureConfig>();

  py::class_<core::PreprocessConfig>(m, "PreprocessConfig", R"doc(
Cleaning before features: statistical outlier removal (sor, sor_mean_k, sor_stddev_mul) and a
voxel grid (voxel_leaf metres, 0 = off). Defaults are the paper's: SOR 50:1, 3 mm voxels.)doc")
      .def(py::init([](bool sor, int meanK, double stddevMul, double voxel) {
             core::PreprocessConfig c;
             c.sorEnabled = sor;
             c.sorMeanK = meanK;
             c.sorStddevMul = stddevMul;
             c.voxelLeaf = voxel;
             return c;
           }),
           py::arg("sor") = true, py::arg("sor_mean_k") = 50, py::arg("sor_stddev_mul") = 1.0,
           py::arg("voxel_leaf") = 0.003)
      .def_readwrite("sor", &core::PreprocessConfig::sorEnabled)
      .def_readwrite("sor_mean_k", &core::PreprocessConfig::sorMeanK)
      .def_readwrite("sor_stddev_mul", &core::PreprocessConfig::sorStddevMul)
      .def_readwrite("voxel_leaf", &core::PreprocessConfig::voxelLeaf)
      .def("__eq__",
           [](const core::PreprocessConfig& a, const core::PreprocessConfig& b) { return a == b; })
      .def("__repr__", [](const core::PreprocessConfig& c) {
        return "<PreprocessConfig " + core::describe(c) + ">";
      });

  py::class_<core::DetectorConfig>(m, "DetectorConfig", R"doc(
A whole detector configuration: preprocess, features and the training options (kernel, gamma, C,
standardise, balance, max_samples, seed, target). config("paper") and config("best") are the
command line's --config presets.)doc")
      .def(py::init([] { return take(core::namedConfig("paper")); }))
      .def_readwrite("preprocess", &core::DetectorConfig::preprocess)
      .def_readwrite("features", &core::DetectorConfig::features)
      .def_property(
          "kernel",
          [](const core::DetectorConfig& c) { return core::kernelName(c.train.svm.kernel); },
          [](core::DetectorConfig& c, const std::string& k) {
            c.train.svm.kernel = take(core::kernelFromName(k));
          })
      .def_property(
          "gamma", [](const core::DetectorConfig& c) { return c.train.svm.gamma; },
          [](core::DetectorConfig& c, double g) { c.train.svm.gamma = g; })
      .def_property(
          "C", [](const core::DetectorConfig& c) { return c.train.svm.C; },
          [](core::DetectorConfig& c, double v) { c.train.svm.C = v; })
      .def_property(
          "balance", [](const core::DetectorConfig& c) { return c.train.svm.balance; },
          [](core::DetectorConfig& c, bool v) { c.train.svm.balance = v; })
      .def_property(
          "standardise", [](const core::DetectorConfig& c) { return c.train.standardise; },
          [](core::DetectorConfig& c, bool v) { c.train.standardise = v; })
      .def_property(
          "max_samples", [](const core::DetectorConfig& c) { return c.train.maxSamples; },
          [](core::DetectorConfig& c, std::size_t v) { c.train.maxSamples = v; })
      .def_property(
          "seed", [](const core::DetectorConfig& c) { return c.train.seed; },
          [](core::DetectorConfig& c, uint32_t v) { c.train.seed = v; })
      .def_property(
          "target",
          [](const core::DetectorConfig& c) {
            return c.train.positiveLabel == 1 ? "pepper" : "peduncle";
          },
          [](core::DetectorConfig& c, const std::string& t) {
            if (t != "peduncle" && t != "pepper")
              throw py::value_error("target: expected 'peduncle' or 'pepper', got '" + t + "'");
            c.train.positiveLabel = t == "pepper" ? 1 : 2;
          })
      .def("__repr__", [](const core::DetectorConfig& c) {
        return "<DetectorConfig " + core::describe(c.preprocess) + ", features " +
               c.features.toList() + ", " + core::kernelName(c.train.svm.kernel) + " gamma " +
               std::to_string(c.train.svm.gamma) + " C " + std::to_string(c.train.svm.C) + ">";
      });
  m.def(
      "config", [](const std::string& name) { return take(core::namedConfig(name)); },
      py::arg("name") = "paper", "The named configuration: 'paper' or 'best' (as --config).");

  m.def(
      "preprocess",
      [](const PyCloud& cloud, const core::PreprocessConfig& config, const py::object& progress) {
        std::optional<core::LabeledCloud> scratch;
        const core::LabeledCloud& c = cloud.toCore(scratch);
        ProgressBridge bridge(progress);
        std::optional<core::Result<core::PreprocessResult>> result;
        {
          py::gil_scoped_release release;
          result.emplace(core::preprocess(c, config, bridge.get()));
        }
        bridge.rethrow();
        core::PreprocessResult r = take(std::move(*result));
        auto map = adopt(std::move(r.sourceToOut));
        return py::make_tuple(PyCloud::fromCore(std::move(r.cloud)), map);
      },
      py::arg("cloud"), py::arg("config") = core::PreprocessConfig{},
      py::arg("progress") = py::none(),
      R"doc(Statistical outlier removal and the label-carrying voxel grid. Returns (cleaned cloud,
source_to_out): per input point the index of its output point, or -1 when removed.)doc");

  m.def(
      "features",
      [](const PyCloud& cloud, const core::FeatureConfig& config, const py::object& progress) {
        std::optional<core::LabeledCloud> scratch;
        const core::LabeledCloud& c = cloud.toCore(scratch);
        ProgressBridge bridge(progress);
        std::optional<core::Result<core::FeatureMatrix>> result;
        {
          py::gil_scoped_release release;
          result.emplace(core::computeFeatures(c, config, bridge.get()));
        }
        bridge.rethrow();
        core::FeatureMatrix f = take(std::move(*result));
        return adoptMatrix(std::move(f.values));
      },
      py::arg("cloud"), py::arg("config") = core::FeatureConfig{}, py::arg("progress") = py::none(),
      R"doc(Per-point features of the cloud as given (no preprocessing: call preprocess() first, as
the detector does): an (N, config.dimension) float32 array, columns config.columns.)doc");

  m.def(
      "evaluate",
      [](const py::object& scores, const py::object& labels, uint32_t positiveLabel) {
        const core::LabelledScores ls = labelledScores(scores, labels, positiveLabel);
        return summaryDict(take(core::summarise(ls)));
      },
      py::arg("scores"), py::arg("labels"), py::arg("positive_label") = 2,
      R"doc(Precision-recall over the labelled points (labels 1, 2, 3; positive = positive_label,
peduncle by default; NaN scores are skipped): a dict with the keys of `peduncle evaluate --json`:
auc_pr (trapezoid), average_precision, points, positives, best_f1, threshold_at_best_f1.)doc");

  m.def(
      "pr_curve",
      [](const py::object& scores, const py::object& labels, uint32_t positiveLabel) {
        const core::LabelledScores ls = labelledScores(scores, labels, positiveLabel);
        core::PrCurve c = take(core::precisionRecall(ls.scores, ls.positive));
        py::dict d;
        d["thresholds"] = adopt(std::move(c.thresholds));
        d["precision"] = adopt(std::move(c.precision));
        d["recall"] = adopt(std::move(c.recall));
        d["auc_pr"] = c.aucPr;
        d["average_precision"] = c.averagePrecision;
        return d;
      },
      py::arg("scores"), py::arg("labels"), py::arg("positive_label") = 2,
      "The precision-recall curve (thresholds decreasing) of the labelled points, as evaluate() "
      "counts them.");
}

}  // namespace peduncle::python
