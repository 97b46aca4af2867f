#pragma once

#include <chrono>
#include <nlohmann/json.hpp>
#include <string>

#include "peduncle/core/base/Error.h"
#include "peduncle/core/eval/Experiments.h"
#include "peduncle/core/pose/CutEvaluation.h"

namespace peduncle::cli {

/// Writes `options.workDir`/report.md and its figures (PNG charts, model_selection/heatmap.png)
/// from the experiments' results, with the paper's numbers (core::paperReference()) beside
/// ours, and returns every number of the report as one JSON object (`reproduce --json`).
/// `started` is when the run began, for the report's total time.
/// The cut poses of one 50-50 model on the test clouds that have truth files.
struct CutPoseRow {
  std::string config;
  core::CutSummary summary;
  std::size_t clouds = 0;
};

core::Result<nlohmann::ordered_json> writeReproduceReport(
    const core::ExperimentsOptions& options, const core::ExperimentsResult& result,
    const std::vector<CutPoseRow>& cutPoses, std::chrono::steady_clock::time_point started);

}  // namespace peduncle::cli
