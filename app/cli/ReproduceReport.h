#pragma once

#include <chrono>
#include <nlohmann/json.hpp>
#include <string>

#include "peduncle/core/base/Error.h"
#include "peduncle/core/eval/Experiments.h"

namespace peduncle::cli {

/// Writes `options.workDir`/report.md and its figures (PNG charts, model_selection/heatmap.png)
/// from the experiments' results, with the paper's numbers (core::paperReference()) beside
/// ours, and returns every number of the report as one JSON object (`reproduce --json`).
/// `started` is when the run began, for the report's total time.
core::Result<nlohmann::ordered_json> writeReproduceReport(
    const core::ExperimentsOptions& options, const core::ExperimentsResult& result,
    std::chrono::steady_clock::time_point started);

}  // namespace peduncle::cli
