#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>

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

}  // namespace peduncle::cli
