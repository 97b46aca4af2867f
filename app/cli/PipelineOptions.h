#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>

#include "peduncle/core/cloud/LabeledCloud.h"
#include "peduncle/core/features/Features.h"
#include "peduncle/core/features/Preprocess.h"

namespace peduncle::cli {

/// --voxel and --sor, shared by features, train, predict and evaluate. Unset flags leave the
/// configuration alone (the paper's defaults, or what a model recorded).
struct PreprocessFlags {
  std::optional<double> voxel;
  std::optional<std::string> sor;
  void add(CLI::App* sub);
  /// Applies the given flags; returns an empty string or a usage error.
  std::string apply(core::PreprocessConfig& config) const;
};

/// --features, --rn, --ri (features and train).
struct FeatureFlags {
  std::optional<std::string> features;
  std::optional<double> rn, ri;
  void add(CLI::App* sub);
  std::string apply(core::FeatureConfig& config) const;
};

/// --scale S: the factor from the clouds' units to metres (0.001 for millimetres), applied by
/// core's reader to every cloud the command reads (core::setDefaultInputScale); a manifest's
/// per-cloud `scale` wins for its cloud. Adding it to a command that has it already is a no-op.
void addScaleOption(CLI::App* sub);

/// Prints core::checkUnits' warning for `cloud` (read from `path`) to stderr, if any, and
/// returns whether there was one. `radius` is the largest radius the command uses (metres).
/// A CLI11 check that the value is a finite number (CLI::Range lets NaN through).
CLI::Validator finiteNumber();

bool warnAboutUnits(const std::string& path, const core::LabeledCloud& cloud, double radius = 0.01);

}  // namespace peduncle::cli
