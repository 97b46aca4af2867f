#pragma once

#include <pybind11/pybind11.h>

#include <vector>

#include "PyCloud.h"
#include "peduncle/core/eval/Evaluate.h"
#include "peduncle/core/features/PreparedCloud.h"

namespace peduncle::python {

/// FeatureConfig, PreprocessConfig, DetectorConfig, preprocess(), features(), evaluate(),
/// pr_curve().
void bindPipeline(pybind11::module_& m);
/// Model, train(), Model.score, evaluate_model(), cutpose().
void bindModel(pybind11::module_& m);
/// load_dataset(), generate().
void bindData(pybind11::module_& m);

/// The evaluate --json keys of a summary.
pybind11::dict summaryDict(const core::EvaluationSummary& s);
/// A prepared cloud (read or in memory, preprocessed, with features) as a Python cloud.
PyCloud preparedToPython(core::PreparedCloud&& prepared);

}  // namespace peduncle::python
