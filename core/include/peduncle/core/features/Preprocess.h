#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "peduncle/core/base/Error.h"
#include "peduncle/core/base/Progress.h"
#include "peduncle/core/cloud/LabeledCloud.h"

namespace peduncle::core {

/// Cleaning before features, as the paper does it: statistical outlier removal, then a voxel
/// grid. Defaults: SOR mean-K 50, std-dev multiplier 1.0; 3 mm voxels.
struct PreprocessConfig {
  bool sorEnabled = true;
  int sorMeanK = 50;
  double sorStddevMul = 1.0;
  double voxelLeaf = 0.003;  ///< metres; 0 disables the voxel grid

  bool operator==(const PreprocessConfig& o) const {
    return sorEnabled == o.sorEnabled && sorMeanK == o.sorMeanK && sorStddevMul == o.sorStddevMul &&
           voxelLeaf == o.voxelLeaf;
  }
};

/// Parses `--sor K:STD` or `--sor off` into the config.
Status parseSorOption(const std::string& text, PreprocessConfig& config);
/// "sor 50:1 voxel 0.003" for logs and reports.
std::string describe(const PreprocessConfig& config);

struct PreprocessResult {
  LabeledCloud cloud;                ///< cleaned cloud (scores dropped)
  std::vector<int32_t> sourceToOut;  ///< per input point: its output point, or -1 if removed
  std::size_t outliersRemoved = 0;
};

/// Statistical outlier removal (PCL) followed by a label-carrying voxel grid: each occupied
/// voxel becomes one point at the centroid of its points, with their mean colour and the
/// majority label (ties go peduncle > pepper > other > unlabelled). Output order is the voxel
/// order, so the result is deterministic.
Result<PreprocessResult> preprocess(const LabeledCloud& cloud, const PreprocessConfig& config,
                                    Progress* progress = nullptr);

/// The voxel grid alone (exposed for tests and the GUI).
Result<PreprocessResult> voxelGrid(const LabeledCloud& cloud, double leaf);

}  // namespace peduncle::core
