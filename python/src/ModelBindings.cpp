#include <pybind11/stl.h>

#include <memory>
#include <optional>
#include <variant>

#include "Arrays.h"
#include "Errors.h"
#include "Pipeline.h"
#include "ProgressBridge.h"
#include "peduncle/core/cloud/LabelSchema.h"
#include "peduncle/core/detector/BatchPredictor.h"
#include "peduncle/core/detector/Detector.h"
#include "peduncle/core/detector/NamedConfig.h"
#include "peduncle/core/pose/CloudCuts.h"

namespace py = pybind11;

namespace peduncle::python {

namespace {

using ModelPtr = std::shared_ptr<core::Model>;

/// A cloud given from Python: a path (read by core) or a Cloud (used as it is).
struct CloudArg {
  std::string path;
  std::string name;
  std::optional<core::LabeledCloud> scratch;
  const core::LabeledCloud* cloud = nullptr;
};

std::vector<CloudArg> cloudArgs(const py::iterable& clouds) {
  std::vector<CloudArg> out;
  for (py::handle h : clouds) {
    CloudArg a;
    if (py::isinstance<PyCloud>(h)) {
      a.cloud = &h.cast<const PyCloud&>().toCore(a.scratch);
      if (a.scratch)  // keep the pointer valid when `out` grows
        a.cloud = nullptr;
      a.name = "cloud " + std::to_string(out.size() + 1);
    } else {
      a.path = py::str(h).cast<std::string>();
      a.name = a.path;
    }
    out.push_back(std::move(a));
  }
  for (auto& a : out)
    if (!a.cloud && a.scratch)
      a.cloud = &*a.scratch;
  if (out.empty())
    throw py::value_error("clouds: expected at least one cloud (a path or a peduncle.Cloud)");
  return out;
}

core::Result<core::PreparedCloud> prepare(const CloudArg& a, const core::PreprocessConfig& pre,
                                          const core::FeatureConfig& feat, core::Progress* p) {
  if (a.cloud)
    return core::prepareCloud(*a.cloud, a.name, pre, feat, p);
  auto r = core::prepareCloud(a.path, pre, feat, p);
  return r;
}

py::object vecOrNone(bool ok, const Eigen::Vector3f& v) {
  if (!ok)
    return py::none();
  return adopt(std::vector<float>{v.x(), v.y(), v.z()});
}

py::dict trainingDict(const core::TrainingInfo& t) {
  py::dict d;
  d["clouds"] = t.clouds;
  d["points"] = t.points;
  d["positives"] = t.positives;
  d["available"] = t.available;
  d["max_samples"] = t.maxSamples;
  d["seed"] = t.seed;
  d["seconds"] = t.seconds;
  d["train_auc_pr"] = t.trainAucPr;
  d["train_average_precision"] = t.trainAveragePrecision;
  return d;
}

}  // namespace

void bindModel(py::module_& m) {
  py::class_<core::Model, ModelPtr>(m, "Model", R"doc(
A trained detector (one model file): the preprocessing and features it expects, the scaling and
the SVM. Model.load(path), model.save(path), model.decision(features), model.score(cloud).)doc")
      .def_static(
          "load",
          [](const std::string& path) {
            return std::make_shared<core::Model>(take(core::Model::load(path)));
          },
          py::arg("path"),
          "Reads a model file; raises peduncle.Error naming the file and the problem.")
      .def(
          "save",
          [](const core::Model& model, const std::string& path) { check(model.save(path)); },
          py::arg("path"), "Writes the model file atomically.")
      .def_property_readonly("features", [](const core::Model& model) { return model.features; })
      .def_property_readonly("preprocess",
                             [](const core::Model& model) { return model.preprocess; })
      .def_property_readonly("dimension", &core::Model::dimension)
      .def_property_readonly("support_vectors", &core::Model::supportVectors)
      .def_property_readonly(
          "kernel", [](const core::Model& model) { return core::kernelName(model.params.kernel); })
      .def_property_readonly("gamma", [](const core::Model& model) { return model.params.gamma; })
      .def_property_readonly("C", [](const core::Model& model) { return model.params.C; })
      .def_property_readonly("standardised",
                             [](const core::Model& model) { return model.scaling.enabled(); })
      .def_property_readonly("target",
                             [](const core::Model& model) {
                               return core::LabelSchema::instance().nameOf(model.positiveLabel);
                             })
      .def_property_readonly("training",
                             [](const core::Model& model) { return trainingDict(model.training); })
      .def(
          "decision",
          [](const core::Model& model, const py::object& features, const py::object& progress) {
            auto f =
                py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(features);
            if (!f || f.ndim() != 2 || f.shape(1) != model.dimension())
              throw py::value_error("features: expected an (N, " +
                                    std::to_string(model.dimension()) + ") array (the model's " +
                                    model.features.toList() + ")");
            ProgressBridge bridge(progress);
            std::vector<double> scores;
            {
              py::gil_scoped_release release;
              scores = core::BatchPredictor(model).decision(f.data(), std::size_t(f.shape(0)),
                                                            bridge.get());
            }
            bridge.rethrow();
            return adopt(std::vector<float>(scores.begin(), scores.end()));
          },
          py::arg("features"), py::arg("progress") = py::none(),
          R"doc(SVM decision values (float32, positive = the model's target class) for an (N, dimension)
feature array, unscaled (the model applies its own scaling).)doc")
      .def(
          "score",
          [](const core::Model& model, const PyCloud& cloud, const py::object& progress) {
            std::optional<core::LabeledCloud> scratch;
            const core::LabeledCloud& c = cloud.toCore(scratch);
            ProgressBridge bridge(progress);
            std::optional<core::Result<core::ScoredCloud>> result;
            {
              py::gil_scoped_release release;
              result.emplace(core::scoreCloud(model, c, "cloud", bridge.get()));
            }
            bridge.rethrow();
            core::ScoredCloud s = take(std::move(*result));
            py::dict d;
            d["scores"] = adopt(std::move(s.scores));
            d["source_scores"] = adopt(std::move(s.sourceScores));
            d["features"] = adoptMatrix(std::move(s.prepared.features.values));
            d["source_to_out"] = adopt(std::move(s.prepared.sourceToOut));
            d["cloud"] = preparedToPython(std::move(s.prepared));
            return d;
          },
          py::arg("cloud"), py::arg("progress") = py::none(),
          R"doc(Scores a cloud through the model's own preprocessing and features (as `peduncle predict`).
Returns a dict: cloud (the preprocessed cloud), features, scores (per preprocessed point),
source_scores (per input point: its voxel's score, NaN where removed), source_to_out.)doc")
      .def("__repr__", [](const core::Model& model) {
        return "<peduncle.Model " + std::string(core::kernelName(model.params.kernel)) + ", " +
               model.features.toList() + ", " + std::to_string(model.supportVectors()) +
               " support vectors>";
      });

  m.def(
      "train",
      [](const py::iterable& clouds, const core::DetectorConfig& config,
         const py::object& progress) {
        std::vector<CloudArg> args = cloudArgs(clouds);
        ProgressBridge bridge(progress);
        std::optional<core::Result<core::Model>> result;
        {
          py::gil_scoped_release release;
          std::vector<core::PreparedCloud> prepared;
          for (std::size_t c = 0; c < args.size() && !result; ++c) {
            core::SubProgress sub(bridge.get(), 0.5 * double(c) / double(args.size()),
                                  0.5 * double(c + 1) / double(args.size()));
            auto p = prepare(args[c], config.preprocess, config.features, sub.get());
            if (!p.ok())
              result.emplace(p.error());
            else
              prepared.push_back(std::move(p).value());
          }
          if (!result) {
            std::vector<const core::PreparedCloud*> inputs;
            for (const auto& p : prepared)
              inputs.push_back(&p);
            core::SubProgress fit(bridge.get(), 0.5, 1.0);
            result.emplace(core::trainDetector(inputs, config, fit.get()));
          }
        }
        bridge.rethrow();
        return std::make_shared<core::Model>(take(std::move(*result)));
      },
      py::arg("clouds"), py::arg("config") = core::DetectorConfig(take(core::namedConfig("paper"))),
      py::arg("progress") = py::none(),
      R"doc(Trains the detector on labelled clouds (paths or peduncle.Cloud objects) with a DetectorConfig
(config("paper") by default; set max_samples for a stratified sample). Returns a Model.)doc");

  m.def(
      "evaluate_model",
      [](const core::Model& model, const std::vector<std::string>& paths,
         const py::object& progress) {
        std::vector<core::EvaluationInput> inputs;
        for (const auto& p : paths)
          inputs.push_back({p, ""});
        ProgressBridge bridge(progress);
        std::optional<core::Result<core::ModelEvaluation>> result;
        {
          py::gil_scoped_release release;
          result.emplace(core::evaluateModel(model, inputs, model.preprocess, bridge.get()));
        }
        bridge.rethrow();
        return summaryDict(take(std::move(*result)).overall);
      },
      py::arg("model"), py::arg("paths"), py::arg("progress") = py::none(),
      "`peduncle evaluate --model M PATH...` as a dict (the same keys as evaluate()).");

  m.def(
      "cutpose",
      [](const core::Model& detector, const PyCloud& cloud, const core::Model* pepperModel,
         double cutDistance, float threshold, const std::string& fruit,
         const std::string& detections, const py::object& progress) {
        core::CutPoseParams params;
        params.cutDistance = cutDistance;
        params.threshold = threshold;
        core::FruitSource source = core::FruitSource::Auto;
        if (fruit == "labels")
          source = core::FruitSource::Labels;
        else if (fruit == "model")
          source = core::FruitSource::Model;
        else if (fruit != "auto")
          throw py::value_error("fruit: expected 'auto', 'labels' or 'model', got '" + fruit + "'");
        if (detections != "model" && detections != "labels")
          throw py::value_error("detections: expected 'model' or 'labels', got '" + detections +
                                "'");
        const auto det =
            detections == "labels" ? core::DetectionSource::Labels : core::DetectionSource::Model;
        std::optional<core::LabeledCloud> scratch;
        const core::LabeledCloud& c = cloud.toCore(scratch);
        ProgressBridge bridge(progress);
        std::optional<core::Result<core::CloudCuts>> result;
        {
          py::gil_scoped_release release;
          result.emplace(
              core::cutPoses(detector, pepperModel, c, "cloud", params, source, det, bridge.get()));
        }
        bridge.rethrow();
        core::CloudCuts cuts = take(std::move(*result));
        py::list peppers;
        for (const core::PepperPose& p : cuts.peppers) {
          const bool ok = p.status == core::CutStatus::Ok;
          py::dict d;
          d["id"] = p.id;
          d["status"] = core::cutStatusName(p.status);
          d["reason"] = p.reason;
          d["cut_point"] = vecOrNone(ok, p.cutPoint);
          d["axis"] = vecOrNone(ok, p.axis);
          d["approach"] = vecOrNone(ok, p.approach);
          d["confidence"] = p.confidence;
          d["support"] = p.support;
          d["fruit_centre"] = vecOrNone(true, p.fruitCentre);
          d["fruit_radius"] = p.fruitRadius;
          d["residual"] = p.residual;
          peppers.append(d);
        }
        return peppers;
      },
      py::arg("model"), py::arg("cloud"), py::arg("pepper_model") = nullptr,
      py::arg("cut_distance") = core::kDefaultCutDistance,
      py::arg("threshold") = core::kDefaultCutThreshold, py::arg("fruit") = "auto",
      py::arg("detections") = "model", py::arg("progress") = py::none(),
      R"doc(Per pepper in view, where to cut its peduncle (as `peduncle cutpose`): a list of dicts with
id, status (ok, no_peduncle, occluded, ambiguous), reason, cut_point, axis, approach (numpy (3,)
float32 in the cloud's frame, metres; None unless ok), confidence, support, fruit_centre,
fruit_radius, residual (metres). The fruit comes from pepper_model (train with
config.target = "pepper") or the cloud's pepper labels.)doc");
}

}  // namespace peduncle::python
