#include <pybind11/stl.h>

#include <optional>

#include "Errors.h"
#include "Pipeline.h"
#include "ProgressBridge.h"
#include "peduncle/core/io/Dataset.h"
#include "peduncle/core/synth/SynthDataset.h"

namespace py = pybind11;

namespace peduncle::python {

namespace {

py::dict datasetDict(const core::Dataset& d) {
  py::dict out;
  out["name"] = d.name;
  out["manifest"] = d.manifestPath;
  out["cut_distance"] = d.cutDistance;
  py::list clouds;
  for (const auto& c : d.clouds) {
    py::dict e;
    e["id"] = c.id;
    e["path"] = c.resolvedPath;
    e["trip"] = c.trip;
    e["colour"] = c.colour;
    e["red_fraction"] = c.redFraction;
    e["truth"] =
        c.resolvedTruth.empty() ? py::object(py::none()) : py::object(py::str(c.resolvedTruth));
    clouds.append(e);
  }
  out["clouds"] = clouds;
  py::dict splits;
  for (const auto& [name, s] : d.splits) {
    py::dict e;
    e["train"] = s.train;
    e["test"] = s.test;
    splits[py::str(name)] = e;
  }
  out["splits"] = splits;
  return out;
}

}  // namespace

void bindData(py::module_& m) {
  m.def(
      "load_dataset",
      [](const std::string& manifest) { return datasetDict(take(core::loadManifest(manifest))); },
      py::arg("manifest"),
      R"doc(Reads a dataset manifest: a dict with name, manifest, cut_distance, clouds (id, path resolved
against the manifest's folder, trip, colour, red_fraction, truth) and splits ({name: {train, test}}).)doc");

  m.def(
      "generate",
      [](const std::string& out, const std::string& preset, int count, uint64_t seed,
         const std::string& colour, const std::string& clutter, int trip, const py::object& peppers,
         double cutDistance, const py::object& progress) {
        core::SynthDatasetSpec spec;
        if (preset == "paper")
          spec = core::paperPreset();
        else if (preset == "sample")
          spec = core::samplePreset();
        else if (preset == "scenes")
          spec = core::scenesPreset();
        else if (preset == "custom") {
          core::PepperColour c = core::PepperColour::Red;
          if (colour == "green")
            c = core::PepperColour::Green;
          else if (colour == "mixed")
            c = core::PepperColour::Mixed;
          else if (colour != "red")
            throw py::value_error("colour: expected red, green or mixed, got '" + colour + "'");
          core::Clutter k = core::Clutter::Low;
          if (clutter == "none")
            k = core::Clutter::None;
          else if (clutter == "high")
            k = core::Clutter::High;
          else if (clutter != "low")
            throw py::value_error("clutter: expected none, low or high, got '" + clutter + "'");
          if (count < 1)
            throw py::value_error("count: expected at least 1, got " + std::to_string(count));
          spec = core::customPreset(count, seed, c, k, trip);
          int lo = 1, hi = 1;
          if (py::isinstance<py::int_>(peppers)) {
            lo = hi = peppers.cast<int>();
          } else {
            auto range = peppers.cast<std::pair<int, int>>();
            lo = range.first;
            hi = range.second;
          }
          if (lo < 1 || hi < lo || hi > 12)
            throw py::value_error("peppers: expected N or (MIN, MAX) between 1 and 12");
          for (auto& cloudSpec : spec.clouds) {
            cloudSpec.params.minPeppers = lo;
            cloudSpec.params.maxPeppers = hi;
          }
        } else {
          throw py::value_error("preset: expected paper, sample, scenes or custom, got '" + preset +
                                "'");
        }
        ProgressBridge bridge(progress);
        std::optional<core::Result<core::Dataset>> result;
        {
          py::gil_scoped_release release;
          result.emplace(core::writeSynthDataset(spec, out, bridge.get(), cutDistance));
        }
        bridge.rethrow();
        return datasetDict(take(std::move(*result)));
      },
      py::arg("out"), py::arg("preset") = "custom", py::arg("count") = 6, py::arg("seed") = 1,
      py::arg("colour") = "red", py::arg("clutter") = "low", py::arg("trip") = 1,
      py::arg("peppers") = 1, py::arg("cut_distance") = core::kDefaultCutDistance,
      py::arg("progress") = py::none(),
      R"doc(Writes synthetic labelled pepper clouds, their truth files and manifest.json into `out` (as
`peduncle generate`): preset "paper" (72), "scenes" (40), "sample" (6), or "custom" with count,
seed, colour, clutter, trip and peppers (N, or (MIN, MAX) for crop-row scenes). The truth files'
cuts are at cut_distance metres along the stalk. Returns the dataset as load_dataset() does.)doc");
}

}  // namespace peduncle::python
